(define (problem bw-5-029)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (on a d)
    (on b c)
    (on c e)
    (ontable d)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on a d)
      (on c b)
      (on d e)
      (on e c))))
