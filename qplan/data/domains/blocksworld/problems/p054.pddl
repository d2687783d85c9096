(define (problem bw-5-054)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (clear e)
    (on d c)
    (on e d)
    (ontable a)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (ontable a)
      (ontable b)
      (ontable c)
      (ontable d)
      (ontable e))))
