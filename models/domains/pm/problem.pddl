; PM initial state and symbolic goal (paper Table V). LSP ignores the goal.
(define (problem pm-block-out-of-reach)
  (:domain pm)
  (:objects o - block t - tool r - robot)
  (:init (Graspable o) (Reachable t) (HandEmpty r) (OnTable o))
  (:goal (InHand o)))
