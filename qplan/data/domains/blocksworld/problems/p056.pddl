(define (problem bw-5-056)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear c)
    (clear d)
    (clear e)
    (on c a)
    (ontable a)
    (ontable b)
    (ontable d)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on b d)
      (on d c))))
