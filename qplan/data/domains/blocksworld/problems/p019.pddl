(define (problem bw-4-019)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear c)
    (on a d)
    (on c b)
    (ontable b)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b d)
      (on d a))))
