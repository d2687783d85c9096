(define (problem bw-3-011)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear a)
    (clear c)
    (on c b)
    (ontable a)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on b a)
      (on c b))))
