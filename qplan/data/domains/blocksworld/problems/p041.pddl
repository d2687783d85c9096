(define (problem bw-3-041)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear b)
    (clear c)
    (on b a)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on c a))))
