(define (problem bw-4-053)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear b)
    (on a d)
    (on b c)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a c))))
