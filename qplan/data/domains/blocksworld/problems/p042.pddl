(define (problem bw-3-042)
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
      (ontable a)
      (ontable b)
      (ontable c))))
