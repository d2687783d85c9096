(define (problem bw-5-081)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear c)
    (clear e)
    (on b d)
    (on e b)
    (ontable a)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b e)
      (on c b)
      (on e d))))
