(define (problem bw-5-040)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear e)
    (on a d)
    (on b c)
    (on c a)
    (on e b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a d)
      (on b e)
      (on d c)
      (on e a))))
