(define (problem bw-4-037)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear d)
    (on a b)
    (on d c)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a d)
      (on b c)
      (on c a))))
