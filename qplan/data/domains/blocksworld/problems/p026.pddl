(define (problem bw-5-026)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (on a d)
    (on b c)
    (on c e)
    (ontable d)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b e))))
