(define (problem bw-4-047)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear d)
    (on a b)
    (on b c)
    (on d a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a c)
      (on d a))))
