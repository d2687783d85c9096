(define (problem bw-5-049)
  (:domain blocksworld)
  (:objects
    a b c d e)
  (:init
    (clear b)
    (clear e)
    (on b d)
    (on c a)
    (on e c)
    (ontable a)
    (ontable d)
    (handempty))
  (:goal
    (and
      (on a b)
      (on d e))))
