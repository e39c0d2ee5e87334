; The initial state of the paper's "Example 16-steps plans" (object-centered
; encoding), reconstructed backwards from the preconditions of the printed
; plan (domains/oc/paper-16.plan); see domains/README.md.
;
;   tableL: a (lying on its left face, right face up)
;   tableM: empty
;   tableR: b (right face down) <- c (left face down) <- d (right face down)
;
; Goal: the tower a-b-c-d-tableR, aligned: every block stands on its under
; face on the on face of the object below it.
(define (problem paper-16)
  (:domain oc)
  (:objects
    a b c d - block
    tablel tablem tabler - table)
  (:init
    (in hand air)
    (isopposite on under) (isopposite under on)
    (isopposite left right) (isopposite right left)
    (isopposite front back) (isopposite back front)
    ; table parts: only the top face is modelled
    (oc on tablel a) (force tablel on)
    (oc on tablem air) (force tablem on)
    (oc on tabler b) (force tabler on)
    ; a on tablel, left face down
    (oc left a tablel) (oc right a air) (force a right)
    (oc on a air) (oc under a air) (oc front a air) (oc back a air)
    ; b on tabler, right face down, c on its left face
    (oc right b tabler) (oc left b c) (force b left)
    (oc on b air) (oc under b air) (oc front b air) (oc back b air)
    ; c on b, left face down, d on its right face
    (oc left c b) (oc right c d) (force c right)
    (oc on c air) (oc under c air) (oc front c air) (oc back c air)
    ; d on c, right face down
    (oc right d c) (oc left d air) (force d left)
    (oc on d air) (oc under d air) (oc front d air) (oc back d air))
  (:goal (and
    (oc under a b) (oc on b a)
    (oc under b c) (oc on c b)
    (oc under c d) (oc on d c)
    (oc under d tabler) (oc on tabler d))))
