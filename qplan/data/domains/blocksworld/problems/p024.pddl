(define (problem bw-3-024)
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
      (on a b)
      (on c a))))
