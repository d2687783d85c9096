(define (problem bw-4-034)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear d)
    (on b c)
    (on c a)
    (on d b)
    (ontable a)
    (handempty))
  (:goal
    (and
      (on a c)
      (on d a))))
