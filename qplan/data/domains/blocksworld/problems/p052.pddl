(define (problem bw-4-052)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear d)
    (on a c)
    (on b a)
    (on d b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b d)
      (on c b))))
