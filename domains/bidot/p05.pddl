; Cups-and-trays problem for the Bidot et al. operators (domains/bidot/).
; Six cups; cup5 can only be held at its top and stands upside down, so it
; cannot be picked; the others are sorted by orientation.
(define (problem p05)
  (:domain bidot)
  (:objects
    cup1 cup2 cup3 cup4 cup5 cup6 - cup
    tray1 tray2 tray3 tray4 - tray)
  (:init
    (emptyhand)
    ; grasp the end that points up, release with the held end up
    (allowpick upright top) (allowpick upsidedown bottom)
    (allowplace upright top) (allowplace upsidedown bottom)
    (islocation tray1) (islocation tray2) (islocation tray3) (islocation tray4)
    (on cup1 tray1) (isoriented cup1 upright) (graspable cup1 top) (graspable cup1 bottom)
    (on cup2 tray1) (isoriented cup2 upsidedown) (graspable cup2 top) (graspable cup2 bottom)
    (on cup3 tray2) (isoriented cup3 upright) (graspable cup3 top) (graspable cup3 bottom)
    (on cup4 tray3) (isoriented cup4 upsidedown) (graspable cup4 top) (graspable cup4 bottom)
    (on cup5 tray4) (isoriented cup5 upsidedown) (graspable cup5 top)
    (on cup6 tray4) (isoriented cup6 upright) (graspable cup6 top) (graspable cup6 bottom))
  (:goal (and
    (on cup1 tray2) (isoriented cup1 upright)
    (on cup3 tray2) (isoriented cup3 upright)
    (on cup6 tray2) (isoriented cup6 upright)
    (on cup2 tray3) (isoriented cup2 upsidedown)
    (on cup4 tray3) (isoriented cup4 upsidedown)
    (on cup5 tray4) (isoriented cup5 upsidedown))))
