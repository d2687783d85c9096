(define (problem bw-5-013)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (clear c)
    (clear e)
    (on e d)
    (ontable a)
    (ontable b)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on b e)
      (on d b))))
