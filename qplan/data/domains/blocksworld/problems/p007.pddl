(define (problem bw-4-007)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear c)
    (on b d)
    (on d a)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on c a)
      (on d c))))
