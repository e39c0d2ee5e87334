; Cups-and-trays problem for the Bidot et al. operators (domains/bidot/).
; Unsolvable: with these transformations a cup keeps its orientation, so
; the upside-down cup1 can never become upright (expected: proven unsolvable).
(define (problem unsolvable-flip)
  (:domain bidot)
  (:objects
    cup1 - cup
    tray1 tray2 - tray)
  (:init
    (emptyhand)
    ; grasp the end that points up, release with the held end up
    (allowpick upright top) (allowpick upsidedown bottom)
    (allowplace upright top) (allowplace upsidedown bottom)
    (islocation tray1) (islocation tray2)
    (on cup1 tray1) (isoriented cup1 upsidedown) (graspable cup1 top) (graspable cup1 bottom))
  (:goal (and
    (on cup1 tray2) (isoriented cup1 upright))))
