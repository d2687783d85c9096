(define (problem bw-5-043)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear c)
    (clear d)
    (on c e)
    (on e b)
    (ontable a)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a e)
      (on c b))))
