(define (problem bw-3-093)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear c)
    (on b a)
    (on c b)
    (ontable a)
    (handempty))
  (:goal
    (and
      (on c a))))
