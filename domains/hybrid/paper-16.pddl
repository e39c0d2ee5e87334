; The initial state of the paper's "Example 16-steps plans" (combined
; observer-object encoding), reconstructed backwards from the preconditions
; of the printed plan (domains/hybrid/paper-16.plan); see domains/README.md.
; The same physical scene as domains/oc/paper-16.pddl:
;
;   tableL: a (horizright)
;   tableM: empty
;   tableR: b (horizleft) <- c (horizright) <- d (horizleft)
;
; Goal: the tower a-b-c-d-tableR, every block upright.
(define (problem paper-16)
  (:domain hybrid)
  (:objects
    a b c d - block
    tablel tablem tabler - table)
  (:init
    (emptyhand)
    (isopposite on under) (isopposite under on)
    (isopposite left right) (isopposite right left)
    ; object-to-observer transformations: side, orientation -> own face
    (o2o on upright ocon) (o2o under upright ocunder)
    (o2o left upright ocright) (o2o right upright ocleft)
    (o2o on upsidedown ocunder) (o2o under upsidedown ocon)
    (o2o left upsidedown ocleft) (o2o right upsidedown ocright)
    (o2o on horizleft ocleft) (o2o under horizleft ocright)
    (o2o left horizleft ocon) (o2o right horizleft ocunder)
    (o2o on horizright ocright) (o2o under horizright ocleft)
    (o2o left horizright ocunder) (o2o right horizright ocon)
    ; table parts: fixed, upright, only the top is used
    (isoriented tablel upright) (force tablel on)
    (isoriented tablem upright) (force tablem on) (clear tablem on) (clear tablem ocon)
    (isoriented tabler upright) (force tabler on)
    ; a on tablel
    (ob under a tablel) (ob on tablel a)
    (isoriented a horizright) (force a on)
    (clear a on) (clear a left) (clear a right)
    (clear a ocon) (clear a ocunder) (clear a ocright)
    ; b on tabler, c on b
    (ob under b tabler) (ob on tabler b)
    (isoriented b horizleft) (force b on)
    (clear b left) (clear b right)
    (clear b ocon) (clear b ocunder)
    ; c on b, d on c
    (ob under c b) (ob on b c)
    (isoriented c horizright) (force c on)
    (clear c left) (clear c right)
    (clear c ocon) (clear c ocunder)
    ; d on c
    (ob under d c) (ob on c d)
    (isoriented d horizleft) (force d on)
    (clear d on) (clear d left) (clear d right)
    (clear d ocon) (clear d ocunder) (clear d ocleft))
  (:goal (and
    (ob under a b) (ob on b a)
    (ob under b c) (ob on c b)
    (ob under c d) (ob on d c)
    (ob under d tabler) (ob on tabler d)
    (isoriented a upright) (isoriented b upright)
    (isoriented c upright) (isoriented d upright))))
