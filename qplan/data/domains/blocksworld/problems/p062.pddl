(define (problem bw-4-062)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear b)
    (clear c)
    (on c d)
    (ontable a)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a d))))
