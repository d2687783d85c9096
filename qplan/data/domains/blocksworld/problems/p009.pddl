(define (problem bw-3-009)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear b)
    (on a c)
    (on b a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a c)
      (on c b))))
