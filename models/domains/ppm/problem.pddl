; PPM initial state and symbolic goal (paper Table V). LSP ignores the goal.
(define (problem ppm-side-graspable-cube)
  (:domain ppm)
  (:objects o - box r - robot)
  (:init (HandEmpty r) (PartGraspable o) (OnTable o))
  (:goal (InHand o)))
