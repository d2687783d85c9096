(define (problem bw-5-089)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear a)
    (clear b)
    (clear c)
    (on a d)
    (on c e)
    (ontable b)
    (ontable d)
    (ontable e)
    (handempty))
  (:goal
    (and
      (on b c)
      (on c d)
      (on d a)
      (on e b))))
