(define (problem bw-4-073)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear d)
    (on b c)
    (on d a)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on b a)
      (on c d))))
