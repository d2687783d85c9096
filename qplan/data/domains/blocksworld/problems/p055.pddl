(define (problem bw-3-055)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear c)
    (on a b)
    (on c a)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on a b)
      (on b c))))
