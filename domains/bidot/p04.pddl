; Cups-and-trays problem for the Bidot et al. operators (domains/bidot/).
; Four cups gathered on one tray.
(define (problem p04)
  (:domain bidot)
  (:objects
    cup1 cup2 cup3 cup4 - cup
    tray1 tray2 tray3 - tray)
  (:init
    (emptyhand)
    ; grasp the end that points up, release with the held end up
    (allowpick upright top) (allowpick upsidedown bottom)
    (allowplace upright top) (allowplace upsidedown bottom)
    (islocation tray1) (islocation tray2) (islocation tray3)
    (on cup1 tray1) (isoriented cup1 upright) (graspable cup1 top) (graspable cup1 bottom)
    (on cup2 tray2) (isoriented cup2 upsidedown) (graspable cup2 top) (graspable cup2 bottom)
    (on cup3 tray3) (isoriented cup3 upsidedown) (graspable cup3 top) (graspable cup3 bottom)
    (on cup4 tray1) (isoriented cup4 upright) (graspable cup4 top) (graspable cup4 bottom))
  (:goal (and
    (on cup1 tray3)
    (on cup2 tray3) (isoriented cup2 upsidedown)
    (on cup3 tray3)
    (on cup4 tray3) (isoriented cup4 upright))))
