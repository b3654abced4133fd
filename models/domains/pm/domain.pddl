; PM — prehensile manipulation (paper Fig. 2c, Table IV): a graspable block lies on the table out of
; the robot's reach, a hook lies within reach. Pick the hook, place it behind the block, pull the
; block into reach with it, put the hook down, pick the block.
(define (domain pm)
  (:requirements :strips :typing :negative-preconditions)
  (:types block tool - item
          item robot - object)
  (:predicates
    (Reachable ?x - item)             ; within the arm's reach
    (Graspable ?o - block)            ; can be grasped directly
    (OnTable ?o - block)              ; rests on the table
    (HandEmpty ?r - robot)            ; the gripper holds nothing
    (InHand ?x - item)                ; the gripper holds it
    (ReadyPull ?t - tool ?o - block)) ; the hook is placed behind the block, ready to pull it

  ; Grasp the hook (the block it is for must be graspable once pulled in).
  (:action pick_tool
    :parameters (?t - tool ?o - block ?r - robot)
    :precondition (and (not (ReadyPull ?t ?o)) (Graspable ?o) (Reachable ?t) (HandEmpty ?r))
    :effect (and (InHand ?t) (not (HandEmpty ?r))))

  ; Move the held hook so that it is behind the unreachable block.
  (:action place_toolmove
    :parameters (?t - tool ?o - block ?r - robot)
    :precondition (and (InHand ?t) (not (HandEmpty ?r)) (not (Reachable ?o)) (not (ReadyPull ?t ?o))
                       (OnTable ?o))
    :effect (ReadyPull ?t ?o))

  ; Drag the block with the hook into the reachable region.
  (:action pull_tool
    :parameters (?t - tool ?o - block ?r - robot)
    :precondition (and (ReadyPull ?t ?o) (InHand ?t) (not (Reachable ?o)) (not (HandEmpty ?r)) (OnTable ?o))
    :effect (Reachable ?o))

  ; Put the hook down on the table.
  (:action place_tool
    :parameters (?t - tool ?r - robot)
    :precondition (and (InHand ?t) (not (HandEmpty ?r)))
    :effect (and (HandEmpty ?r) (not (InHand ?t))))

  ; Grasp the block.
  (:action pick_object
    :parameters (?o - block ?r - robot)
    :precondition (and (Reachable ?o) (Graspable ?o) (HandEmpty ?r))
    :effect (and (InHand ?o) (not (HandEmpty ?r)))))
