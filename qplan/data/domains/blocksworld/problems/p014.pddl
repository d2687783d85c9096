(define (problem bw-5-014)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear c)
    (clear d)
    (clear e)
    (on e a)
    (ontable a)
    (ontable b)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b a)
      (on c d))))
