(define (problem bw-3-074)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear a)
    (on a c)
    (on c b)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on a b)
      (on c a))))
