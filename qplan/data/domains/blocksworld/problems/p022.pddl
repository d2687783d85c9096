(define (problem bw-5-022)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear c)
    (clear d)
    (clear e)
    (on c a)
    (on e b)
    (ontable a)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a e)
      (on b c)
      (on e d))))
