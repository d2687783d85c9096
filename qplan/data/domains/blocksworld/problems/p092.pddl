(define (problem bw-5-092)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear e)
    (on b c)
    (on c a)
    (on e d)
    (ontable a)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on b a)
      (on d e))))
