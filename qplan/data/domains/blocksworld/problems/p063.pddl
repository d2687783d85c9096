(define (problem bw-3-063)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear a)
    (clear b)
    (on b c)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b a))))
