(define (problem bw-4-080)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear b)
    (clear c)
    (clear d)
    (on b a)
    (ontable a)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a d)
      (on b a))))
