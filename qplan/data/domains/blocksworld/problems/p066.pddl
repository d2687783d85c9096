(define (problem bw-4-066)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear c)
    (on a b)
    (on b d)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on c b))))
