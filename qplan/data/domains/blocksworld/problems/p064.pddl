(define (problem bw-5-064)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear c)
    (clear e)
    (on c d)
    (on e a)
    (ontable a)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on b d)
      (on e c))))
