(define (problem bw-5-065)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear c)
    (clear e)
    (on c a)
    (on e d)
    (ontable a)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a b)
      (on b c)
      (on c e)
      (on e d))))
