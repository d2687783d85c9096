(define (problem gripper-3-2-097)
  (:domain gripper)
  (:objects
    room1 room2 room3 - room
    ball1 ball2 - ball
    left right - gripper)
  (:init
    (at-robby room1)
    (free left)
    (free right)
    (at ball1 room3)
    (at ball2 room1))
  (:goal
    (and
      (at ball1 room2)
      (at ball2 room3))))
