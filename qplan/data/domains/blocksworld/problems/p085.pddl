(define (problem bw-5-085)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear c)
    (clear d)
    (on b e)
    (on c b)
    (on d a)
    (ontable a)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on c a)
      (on e d))))
