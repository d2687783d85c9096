(define (problem bw-4-023)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear c)
    (clear d)
    (on b a)
    (ontable a)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on b c)
      (on d a))))
