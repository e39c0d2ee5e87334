; b stands on a on table t1, c on table t2.  Goal: c on a.
(define (problem bidot-stack-p01)
  (:domain bidot-stack)
  (:objects a b c - thing t1 t2 t3 - table)
  (:init
    (emptyhand)
    (allowpick upright top) (allowplace upright top)
    (islocation t1) (islocation t2) (islocation t3)
    (islocation a) (islocation b) (islocation c)
    (graspable a top) (graspable b top) (graspable c top)
    (on a t1) (isoriented a upright)
    (on b a) (isoriented b upright)
    (on c t2) (isoriented c upright))
  (:goal (and (on c a))))
