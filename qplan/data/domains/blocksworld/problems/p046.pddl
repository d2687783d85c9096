(define (problem bw-4-046)
  (:domain blocksworld)
  (:objects
    a b c d)
  (:init
    (clear a)
    (clear b)
    (on a c)
    (on b d)
    (ontable c)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on d a))))
