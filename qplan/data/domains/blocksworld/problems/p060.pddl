(define (problem bw-3-060)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear b)
    (clear c)
    (on c a)
    (ontable a)
    (ontable b)
    (handempty))
  (:goal
    (and
      (on a b)
      (on b c))))
