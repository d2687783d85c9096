(define (problem bw-3-097)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear b)
    (on b c)
    (on c a)
    (ontable a)
    (handempty))
  (:goal
    (and
      (ontable a)
      (ontable b)
      (ontable c))))
