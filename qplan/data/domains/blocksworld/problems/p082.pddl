(define (problem bw-5-082)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (clear c)
    (clear d)
    (clear e)
    (ontable a)
    (ontable b)
    (ontable c)
    (ontable d)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on b e)
      (on d a)
      (on e c))))
