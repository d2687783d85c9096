(define (problem bw-5-030)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear c)
    (on b d)
    (on c b)
    (on d e)
    (on e a)
    (ontable a)
    (handempty))
  (:goal
    (and
      (on b a)
      (on e d))))
