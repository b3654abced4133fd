; NPM — non-prehensile manipulation (paper Fig. 2a, Table IV): a box that cannot be grasped lies on
; the table next to a wall. The robot pushes or pulls it flush against the wall, pivots it about the
; bottom edge in contact with the wall (the wall acts as a passive finger), then pulls it back to the
; centre. Operator names: the skill policy, then what the skill is used for.
(define (domain npm)
  (:requirements :strips :typing :negative-preconditions)
  (:types box - object)
  (:predicates
    (AtEdge ?o - box)      ; overhangs the table edge (never true in NPM; shared with PPM)
    (AtWall ?o - box)      ; a face is flush against the wall
    (AfterFlip ?o - box)   ; has been pivoted by 90 degrees against the wall
    (OnTable ?o - box))    ; rests on the table

  ; Push the box until a face is flush against the wall.
  (:action push_wall
    :parameters (?o - box)
    :precondition (and (not (AtEdge ?o)) (not (AtWall ?o)) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AtWall ?o))

  ; Rotate the box about its bottom edge against the wall (goal-augmented pivoting skill).
  (:action pivot
    :parameters (?o - box)
    :precondition (and (AtWall ?o) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AfterFlip ?o))

  ; Pull the box (planar pulling) until a face is flush against the wall.
  (:action pull_wall
    :parameters (?o - box)
    :precondition (and (not (AtEdge ?o)) (not (AtWall ?o)) (not (AfterFlip ?o)) (OnTable ?o))
    :effect (AtWall ?o))

  ; Pull the flipped box away from the wall to its target on the table.
  (:action pull_center
    :parameters (?o - box)
    :precondition (and (AtWall ?o) (AfterFlip ?o) (OnTable ?o))
    :effect (not (AtWall ?o))))
