(define (problem bw-5-075)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear c)
    (clear d)
    (on b a)
    (on d e)
    (on e b)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on c e)
      (on d b)
      (on e a))))
