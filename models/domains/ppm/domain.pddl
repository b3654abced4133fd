; PPM — partly-prehensile manipulation (paper Fig. 2b, Table IV): a cube that can be grasped only
; from its sides. Either push or pull it until it overhangs the table edge and grasp it from the
; side (pick_edge), or flip it against the wall (push_wall/pull_wall, pivot, pull_center) so that a
; graspable face points up and grasp it from above (pick_center).
(define (domain ppm)
  (:requirements :strips :typing :negative-preconditions)
  (:types box robot - object)
  (:predicates
    (AtEdge ?o - box)          ; overhangs the table edge: graspable from the side
    (AtWall ?o - box)          ; a face is flush against the wall
    (AfterFlip ?o - box)       ; has been pivoted by 90 degrees against the wall
    (OnTable ?o - box)         ; rests on the table
    (PartGraspable ?o - box)   ; graspable only from some directions
    (HandEmpty ?r - robot)     ; the gripper holds nothing
    (InHand ?o - box))         ; the gripper holds the box

  ; Shared with NPM: to the wall, pivot, back to the centre.
  (:action push_wall
    :parameters (?o - box)
    :precondition (and (not (AtEdge ?o)) (not (AtWall ?o)) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AtWall ?o))

  (:action pivot
    :parameters (?o - box)
    :precondition (and (AtWall ?o) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AfterFlip ?o))

  (:action pull_wall
    :parameters (?o - box)
    :precondition (and (not (AtEdge ?o)) (not (AtWall ?o)) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AtWall ?o))

  (:action pull_center
    :parameters (?o - box)
    :precondition (and (AtWall ?o) (AfterFlip ?o) (OnTable ?o))
    :effect (not (AtWall ?o)))

  ; Pull the cube until it overhangs the table edge.
  (:action pull_edge
    :parameters (?o - box)
    :precondition (and (not (AtEdge ?o)) (not (AtWall ?o)) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AtEdge ?o))

  ; Grasp the overhanging cube from its side.
  (:action pick_edge
    :parameters (?o - box ?r - robot)
    :precondition (and (AtEdge ?o) (PartGraspable ?o) (HandEmpty ?r))
    :effect (and (InHand ?o) (not (HandEmpty ?r))))

  ; Grasp the flipped cube, back in the open, from above.
  (:action pick_center
    :parameters (?o - box ?r - robot)
    :precondition (and (not (AtWall ?o)) (AfterFlip ?o) (PartGraspable ?o) (HandEmpty ?r))
    :effect (and (InHand ?o) (not (HandEmpty ?r))))

  ; Push the cube until it overhangs the table edge.
  (:action push_edge
    :parameters (?o - box)
    :precondition (and (not (AtEdge ?o)) (not (AtWall ?o)) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AtEdge ?o)))
