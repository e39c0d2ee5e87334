; Cups-and-trays problem for the Bidot et al. operators (domains/bidot/).
; Two cups, one upside down, swap trays; orientations kept.
(define (problem p02)
  (:domain bidot)
  (:objects
    cup1 cup2 - cup
    tray1 tray2 - tray)
  (:init
    (emptyhand)
    ; grasp the end that points up, release with the held end up
    (allowpick upright top) (allowpick upsidedown bottom)
    (allowplace upright top) (allowplace upsidedown bottom)
    (islocation tray1) (islocation tray2)
    (on cup1 tray1) (isoriented cup1 upright) (graspable cup1 top) (graspable cup1 bottom)
    (on cup2 tray2) (isoriented cup2 upsidedown) (graspable cup2 top) (graspable cup2 bottom))
  (:goal (and
    (on cup1 tray2) (isoriented cup1 upright)
    (on cup2 tray1) (isoriented cup2 upsidedown))))
