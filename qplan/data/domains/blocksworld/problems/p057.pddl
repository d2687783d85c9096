(define (problem bw-4-057)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (on a c)
    (on b d)
    (on c b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a b)
      (on b c)
      (on c d))))
