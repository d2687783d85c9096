(define (problem bw-5-090)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear c)
    (on b d)
    (on d e)
    (on e a)
    (ontable a)
    (ontable c)
    (handempty))
  (:goal
    (and
      (on a d)
      (on e c))))
