(define (problem bw-4-058)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear c)
    (clear d)
    (on b a)
    (on c b)
    (ontable a)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a b)
      (on b c)
      (on c d))))
