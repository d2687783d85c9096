(define (problem bw-5-012)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear d)
    (on a e)
    (on b a)
    (on c b)
    (on d c)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on c d)
      (on d b)
      (on e a))))
