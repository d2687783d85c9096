(define (problem bw-4-083)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear b)
    (clear c)
    (clear d)
    (ontable a)
    (ontable b)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b d))))
