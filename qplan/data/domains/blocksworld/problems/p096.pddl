(define (problem bw-5-096)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear c)
    (clear e)
    (on a d)
    (on d b)
    (ontable b)
    (ontable c)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on d a)
      (on e d))))
