(define (problem bw-3-027)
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
      (on a c))))
