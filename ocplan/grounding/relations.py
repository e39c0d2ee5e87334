"""The object-centered vocabulary shared by the scenes, the oracle and ``ocplan ground``.

``(oc F x y)``: object y touches face F of object x, F in x's OWN frame:
on = +z, under = -z, right = +x, left = -x, back = +y, front = -y.  y is ``air``
when nothing touches the face and ``hand`` when the hand grasps it.
``(in hand x)``: the hand holds x (``(in hand air)``: the hand is empty).
``(force x F)``: face F of x is the one pointing up.
The paper's ``on o1 o2`` (o2 is on o1) is ``(oc on o1 o2)``.  Pure Python: no numpy.
"""
from __future__ import annotations

from ocplan.scene import FACE_NORMALS, OPPOSITE_FACE

FACES = ("on", "under", "left", "right", "front", "back")  # the order of outputs
# face -> (axis index in the object's frame, sign), from the shared face normals
FACE_AXIS = {face: next((i, v) for i, v in enumerate(n) if v) for face, n in FACE_NORMALS.items()}
OPPOSITE = OPPOSITE_FACE
AIR = "air"
HAND = "hand"
TABLE_PARTS = ("tablel", "tablem", "tabler")


def face_of(axis: int, sign: int) -> str:
    """The face whose outward normal is +/- the given local axis."""
    for face, (a, s) in FACE_AXIS.items():
        if a == axis and s == (1 if sign > 0 else -1):
            return face
    raise ValueError(f"no face for axis {axis} sign {sign}")
