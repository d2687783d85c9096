(define (problem bw-5-067)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear e)
    (on a c)
    (on b a)
    (on c d)
    (ontable d)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on b c)
      (on e d))))
