(define (problem bw-4-095)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear c)
    (on a d)
    (on c a)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on b a)
      (on c b)
      (on d c))))
