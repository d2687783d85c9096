(define (problem bw-4-051)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear d)
    (on a b)
    (on d c)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on c a)
      (on d c))))
