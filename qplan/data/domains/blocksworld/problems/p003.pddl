(define (problem bw-4-003)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear c)
    (clear d)
    (on c a)
    (ontable a)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on c b)
      (on d a))))
