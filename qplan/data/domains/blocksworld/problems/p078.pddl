(define (problem bw-5-078)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear d)
    (clear e)
    (on a c)
    (on e a)
    (ontable b)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on c a)
      (on d c))))
