(define (problem bw-3-086)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear c)
    (on a b)
    (on c a)
    (ontable b)
    (handempty))
  (:goal
    (and
      (ontable a)
      (ontable b)
      (ontable c))))
