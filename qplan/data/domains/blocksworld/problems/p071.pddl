(define (problem bw-4-071)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear c)
    (on a d)
    (on b a)
    (on c b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a b)
      (on d a))))
