; NPM initial state and symbolic goal (paper Table V). LSP ignores the goal: it plans to a geometric
; target; the STAP-style baseline needs the goal.
(define (problem npm-box-by-the-wall)
  (:domain npm)
  (:objects o - box)
  (:init (OnTable o))
  (:goal (and (AfterFlip o) (not (AtWall o)))))
