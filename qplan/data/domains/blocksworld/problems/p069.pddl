(define (problem bw-4-069)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear c)
    (clear d)
    (on d b)
    (ontable a)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on b c)
      (on c a)
      (on d b))))
