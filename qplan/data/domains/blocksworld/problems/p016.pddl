(define (problem bw-5-016)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear c)
    (clear e)
    (on b d)
    (on c b)
    (on d a)
    (ontable a)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on c b)
      (on d e))))
