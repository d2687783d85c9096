(define (problem bw-5-036)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear c)
    (on a d)
    (on b e)
    (on c a)
    (on d b)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on b d)
      (on c e))))
