(define (problem bw-5-039)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear c)
    (on b d)
    (on c b)
    (on d e)
    (ontable a)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on a d)
      (on b c)
      (on c a))))
