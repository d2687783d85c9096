(define (problem bw-5-087)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (on a c)
    (on b d)
    (on c e)
    (on e b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a d)
      (on c a)
      (on d b)
      (on e c))))
