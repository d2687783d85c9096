(define (problem bw-4-015)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear c)
    (on a b)
    (on c d)
    (on d a)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on c b)
      (on d c))))
