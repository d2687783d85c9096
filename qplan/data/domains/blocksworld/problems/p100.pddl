(define (problem bw-4-100)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear b)
    (clear d)
    (on d c)
    (ontable a)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on c b)
      (on d c))))
