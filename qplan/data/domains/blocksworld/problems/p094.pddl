(define (problem bw-3-094)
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
      (on b a))))
