(define (problem grippers-1-3-3-071)
  (:domain grippers)
  (:objects
    robot1 - robot
    lgripper1 rgripper1 - gripper
    room1 room2 room3 - room
    ball1 ball2 ball3 - ball)
  (:init
    (at-robby robot1 room3)
    (free robot1 lgripper1)
    (free robot1 rgripper1)
    (at ball1 room1)
    (at ball2 room3)
    (at ball3 room2))
  (:goal
    (and
      (at ball1 room3)
      (at ball2 room1)
      (at ball3 room2))))
