(define (problem bw-4-005)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear c)
    (on c d)
    (on d a)
    (ontable a)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on a c)
      (on d b))))
