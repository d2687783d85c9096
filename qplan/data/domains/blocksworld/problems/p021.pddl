(define (problem bw-4-021)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear b)
    (clear d)
    (on a c)
    (ontable b)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on c d)
      (on d a))))
