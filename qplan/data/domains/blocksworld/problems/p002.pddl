(define (problem bw-4-002)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear d)
    (on c b)
    (on d c)
    (ontable a)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on b d)
      (on d c))))
