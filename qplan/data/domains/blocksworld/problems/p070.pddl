(define (problem bw-4-070)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (on a c)
    (on b d)
    (on c b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (ontable a)
      (ontable b)
      (ontable c)
      (ontable d))))
