(define (problem bw-5-004)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear c)
    (clear d)
    (on c e)
    (on d a)
    (ontable a)
    (ontable b)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on b e)
      (on c b)
      (on e a))))
