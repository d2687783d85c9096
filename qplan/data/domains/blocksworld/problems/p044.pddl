(define (problem bw-3-044)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear a)
    (clear b)
    (on a c)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on b c)
      (on c a))))
