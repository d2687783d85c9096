; Gripper: one robot with two grippers carries balls between rooms.
; Written for qplan.
(define (domain gripper)
  (:requirements :strips :typing)
  (:types room ball gripper)
  (:predicates
    (at-robby ?room - room)
    (at ?b - ball ?room - room)
    (free ?g - gripper)
    (carry ?b - ball ?g - gripper))

  (:action move
    :parameters (?from - room ?to - room)
    :precondition (at-robby ?from)
    :effect (and (at-robby ?to) (not (at-robby ?from))))

  (:action pick
    :parameters (?b - ball ?room - room ?g - gripper)
    :precondition (and (at ?b ?room) (at-robby ?room) (free ?g))
    :effect (and (carry ?b ?g) (not (at ?b ?room)) (not (free ?g))))

  (:action drop
    :parameters (?b - ball ?room - room ?g - gripper)
    :precondition (and (carry ?b ?g) (at-robby ?room))
    :effect (and (at ?b ?room) (free ?g) (not (carry ?b ?g)))))
