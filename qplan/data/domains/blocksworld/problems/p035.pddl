(define (problem bw-4-035)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear d)
    (on a c)
    (on c b)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (ontable a)
      (ontable b)
      (ontable c)
      (ontable d))))
