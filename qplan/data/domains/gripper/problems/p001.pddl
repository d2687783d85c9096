(define (problem gripper-2-3-001)
  (:domain gripper)
  (:objects
    room1 room2 - room
    ball1 ball2 ball3 - ball
    left right - gripper)
  (:init
    (at-robby room1)
    (free left)
    (free right)
    (at ball1 room2)
    (at ball2 room1)
    (at ball3 room1))
  (:goal
    (and
      (at ball1 room1)
      (at ball2 room1)
      (at ball3 room1))))
