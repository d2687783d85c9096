(define (problem bw-4-020)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear c)
    (on a b)
    (on c d)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on b d))))
