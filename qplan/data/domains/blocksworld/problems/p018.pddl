(define (problem bw-5-018)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear d)
    (on a c)
    (on b a)
    (on d e)
    (ontable c)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on a b)
      (on b d)
      (on c a))))
