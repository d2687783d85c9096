(define (problem bw-3-088)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear a)
    (clear c)
    (on a b)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on b c)
      (on c a))))
