(define (problem bw-3-061)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear b)
    (on b c)
    (on c a)
    (ontable a)
    (handempty))
  (:goal
    (and
      (on a c)
      (on c b))))
