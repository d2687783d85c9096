(define (problem bw-4-008)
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
      (on c b)
      (on d c))))
