; Cups-and-trays problem for the Bidot et al. operators (domains/bidot/).
; Eight cups over four trays, every cup moves one tray on.
(define (problem p06)
  (:domain bidot)
  (:objects
    cup1 cup2 cup3 cup4 cup5 cup6 cup7 cup8 - cup
    tray1 tray2 tray3 tray4 - tray)
  (:init
    (emptyhand)
    ; grasp the end that points up, release with the held end up
    (allowpick upright top) (allowpick upsidedown bottom)
    (allowplace upright top) (allowplace upsidedown bottom)
    (islocation tray1) (islocation tray2) (islocation tray3) (islocation tray4)
    (on cup1 tray1) (isoriented cup1 upright) (graspable cup1 top) (graspable cup1 bottom)
    (on cup2 tray2) (isoriented cup2 upright) (graspable cup2 top) (graspable cup2 bottom)
    (on cup3 tray3) (isoriented cup3 upsidedown) (graspable cup3 top) (graspable cup3 bottom)
    (on cup4 tray4) (isoriented cup4 upright) (graspable cup4 top) (graspable cup4 bottom)
    (on cup5 tray1) (isoriented cup5 upright) (graspable cup5 top) (graspable cup5 bottom)
    (on cup6 tray2) (isoriented cup6 upsidedown) (graspable cup6 top) (graspable cup6 bottom)
    (on cup7 tray3) (isoriented cup7 upright) (graspable cup7 top) (graspable cup7 bottom)
    (on cup8 tray4) (isoriented cup8 upright) (graspable cup8 top) (graspable cup8 bottom))
  (:goal (and
    (on cup1 tray2) (isoriented cup1 upright)
    (on cup2 tray3) (isoriented cup2 upright)
    (on cup3 tray4) (isoriented cup3 upsidedown)
    (on cup4 tray1) (isoriented cup4 upright)
    (on cup5 tray2) (isoriented cup5 upright)
    (on cup6 tray3) (isoriented cup6 upsidedown)
    (on cup7 tray4) (isoriented cup7 upright)
    (on cup8 tray1) (isoriented cup8 upright))))
