(define (problem grippers-1-3-5-086)
  (:domain grippers)
  (:objects
    robot1 - robot
    lgripper1 rgripper1 - gripper
    room1 room2 room3 - room
    ball1 ball2 ball3 ball4 ball5 - ball)
  (:init
    (at-robby robot1 room2)
    (free robot1 lgripper1)
    (free robot1 rgripper1)
    (at ball1 room2)
    (at ball2 room3)
    (at ball3 room3)
    (at ball4 room3)
    (at ball5 room3))
  (:goal
    (and
      (at ball1 room1)
      (at ball2 room1)
      (at ball3 room2)
      (at ball4 room1)
      (at ball5 room3))))
