(define (problem bw-3-045)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear a)
    (on a b)
    (on b c)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on c b))))
