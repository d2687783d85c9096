(define (problem bw-5-076)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (clear d)
    (on c e)
    (on d c)
    (ontable a)
    (ontable b)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on d c)
      (on e b))))
