; Grippers: several robots, each with its own grippers, carry balls between rooms.
; Written for qplan; action arguments follow the order robot, ball, room, gripper.
(define (domain grippers)
  (:requirements :strips :typing)
  (:types robot room ball gripper)
  (:predicates
    (at-robby ?r - robot ?room - room)
    (at ?b - ball ?room - room)
    (free ?r - robot ?g - gripper)
    (carry ?r - robot ?b - ball ?g - gripper))

  (:action move
    :parameters (?r - robot ?from - room ?to - room)
    :precondition (at-robby ?r ?from)
    :effect (and (at-robby ?r ?to) (not (at-robby ?r ?from))))

  (:action pick
    :parameters (?r - robot ?b - ball ?room - room ?g - gripper)
    :precondition (and (at ?b ?room) (at-robby ?r ?room) (free ?r ?g))
    :effect (and (carry ?r ?b ?g) (not (at ?b ?room)) (not (free ?r ?g))))

  (:action drop
    :parameters (?r - robot ?b - ball ?room - room ?g - gripper)
    :precondition (and (carry ?r ?b ?g) (at-robby ?r ?room))
    :effect (and (at ?b ?room) (free ?r ?g) (not (carry ?r ?b ?g)))))
