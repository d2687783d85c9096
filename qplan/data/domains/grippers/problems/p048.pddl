(define (problem grippers-3-4-5-048)
  (:domain grippers)
  (:objects
    robot1 robot2 robot3 - robot
    lgripper1 rgripper1 lgripper2 rgripper2 lgripper3 rgripper3 - gripper
    room1 room2 room3 room4 - room
    ball1 ball2 ball3 ball4 ball5 - ball)
  (:init
    (at-robby robot1 room4)
    (at-robby robot2 room2)
    (at-robby robot3 room1)
    (free robot1 lgripper1)
    (free robot1 rgripper1)
    (free robot2 lgripper2)
    (free robot2 rgripper2)
    (free robot3 lgripper3)
    (free robot3 rgripper3)
    (at ball1 room2)
    (at ball2 room3)
    (at ball3 room1)
    (at ball4 room4)
    (at ball5 room1))
  (:goal
    (and
      (at ball1 room3)
      (at ball2 room4)
      (at ball3 room4)
      (at ball4 room2)
      (at ball5 room4))))
