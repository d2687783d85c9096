(define (problem bw-5-010)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear d)
    (clear e)
    (on a c)
    (on d b)
    (on e a)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a e)
      (on b d)
      (on c b)
      (on d a))))
