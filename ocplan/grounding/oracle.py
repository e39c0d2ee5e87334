"""The geometric oracle: a teacher that answers from the simulation's contacts.

``GeometricOracle()(scene, predicate, x, y)``:

* a face predicate F (on, under, left, right, front, back): y touches face F of x,
  F in x's own frame, i.e. the planning fact ``(oc F x y)``;
* ``in``: x is the hand and y touches it (the hand touches only what it holds).

The contacts come from ``scene.meta["contacts"]`` when the scene generator
recorded them; otherwise they are computed once per scene by loading its poses
into PyBullet and querying closest points (``scenes.contacts_of``).
"""
from __future__ import annotations

from ocplan.errors import InputError
from ocplan.grounding.relations import FACES, HAND
from ocplan.scene import Scene


class GeometricOracle:
    """A teacher callable answering object-centered predicates from contacts."""

    def __init__(self) -> None:
        self._cache: dict[int, tuple[Scene, set[tuple[str, str, str]]]] = {}

    def touching(self, scene: Scene) -> set[tuple[str, str, str]]:
        """Facts (face, x, y): y touches face of x, both directions of every contact."""
        cached = self._cache.get(id(scene))
        if cached is not None and cached[0] is scene:
            return cached[1]
        contacts = scene.meta.get("contacts")
        if contacts is None:
            from ocplan.grounding.scenes import contacts_of

            contacts = contacts_of(scene)
        facts = set()
        for entry in contacts:
            try:
                a, face_a, b, face_b = entry
            except (TypeError, ValueError):
                raise InputError(f"scene meta: bad contact entry {entry!r}") from None
            facts.add((face_a, a, b))
            facts.add((face_b, b, a))
        if len(self._cache) > 1024:
            self._cache.clear()
        self._cache[id(scene)] = (scene, facts)
        return facts

    def __call__(self, scene: Scene, predicate: str, x: str, y: str) -> bool:
        facts = self.touching(scene)
        if predicate == "in":
            return x == HAND and any(f[1] == HAND and f[2] == y for f in facts)
        if predicate not in FACES:
            raise InputError(f"the geometric oracle does not know predicate {predicate!r}")
        return (predicate, x, y) in facts
