(define (problem bw-4-038)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (on a c)
    (on c d)
    (on d b)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on a b))))
