(define (problem bw-4-091)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear d)
    (on b c)
    (on d b)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a c))))
