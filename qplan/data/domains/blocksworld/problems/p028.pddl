(define (problem bw-5-028)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear e)
    (on b a)
    (on d c)
    (on e d)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a b)
      (on b d))))
