(define (problem bw-4-031)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear b)
    (on a c)
    (on c d)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a d)
      (on c b)
      (on d c))))
