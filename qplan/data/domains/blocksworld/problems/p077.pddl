(define (problem bw-4-077)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear c)
    (clear d)
    (on d a)
    (ontable a)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a d))))
