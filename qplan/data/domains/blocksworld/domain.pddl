; Blocksworld, four operators: a hand moves one clear block at a time.
; Written for qplan.
(define (domain blocksworld)
  (:requirements :strips)
  (:predicates
    (on ?top ?below)
    (ontable ?b)
    (clear ?b)
    (handempty)
    (holding ?b))

  (:action pick-up
    :parameters (?b)
    :precondition (and (handempty) (ontable ?b) (clear ?b))
    :effect (and (holding ?b)
                 (not (handempty)) (not (ontable ?b)) (not (clear ?b))))

  (:action put-down
    :parameters (?b)
    :precondition (holding ?b)
    :effect (and (ontable ?b) (clear ?b) (handempty)
                 (not (holding ?b))))

  (:action stack
    :parameters (?b ?target)
    :precondition (and (holding ?b) (clear ?target))
    :effect (and (on ?b ?target) (clear ?b) (handempty)
                 (not (holding ?b)) (not (clear ?target))))

  (:action unstack
    :parameters (?b ?below)
    :precondition (and (handempty) (on ?b ?below) (clear ?b))
    :effect (and (holding ?b) (clear ?below)
                 (not (handempty)) (not (on ?b ?below)) (not (clear ?b)))))
