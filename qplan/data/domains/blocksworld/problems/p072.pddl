(define (problem bw-5-072)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (clear e)
    (on a d)
    (on e c)
    (ontable b)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a c)
      (on b e)
      (on d b))))
