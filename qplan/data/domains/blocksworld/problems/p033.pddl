(define (problem bw-3-033)
  (:domain blocksworld)
  (:objects
    a b c)
  (:init
    (clear a)
    (clear b)
    (clear c)
    (ontable a)
    (ontable b)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a c)
      (on c b))))
