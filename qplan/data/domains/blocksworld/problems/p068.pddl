(define (problem bw-5-068)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear c)
    (clear e)
    (on b d)
    (on c b)
    (on e a)
    (ontable a)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on c e)
      (on d c)
      (on e a))))
