(define (problem bw-5-084)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear d)
    (on a e)
    (on b a)
    (on d b)
    (on e c)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on b a)
      (on c b)
      (on d c)
      (on e d))))
