"""The physical meaning of a planning domain, read from ``physics.json`` next to it.

The physics replay knows only two kinds of action, pick and place, and only
boxes and cylinders touching face to face.  Which schema parameter is the
object, the location, the grasped face or the contact faces, how the domain's
face and orientation names map to axes, and how to read the initial poses from
the problem's facts is declared per domain in this file, so that a user's own
domain can declare it too.  Format (all keys but ``format``, ``faces`` and
``actions`` optional)::

    {"format": "ocplan-physics", "version": 1,
     "faces": {"on": "+z", "under": "-z", "right": "+x", "left": "-x",
               "back": "+y", "front": "-y"},          # face name -> the object's own axis
     "directions": {"on": "+z", ...},                 # observer relation -> world axis
     "orientations": {"upright": {"-z": "under", "-y": "front"}},
                                                      # orientation -> which face points where
     "orientation_facts": ["o2o", "?direction", "?orientation", "?face"],
                                                      # or: read that table from the problem
     "abstract_objects": ["air", "hand"],             # names that are no bodies
     "static_types": ["table"],                       # objects of these types are fixed
     "bodies": {"default": {"shape": "box", "size": [0.05, 0.05, 0.05], "mass": 0.1},
                "static": {"tablel": {"size": [0.2, 0.2, 0.04], "position": [-0.25, 0, -0.02]}}},
     "state": {                                       # how to read the initial poses
        "face_contacts": [{"atom": ["oc", "?face", "?base", "?other"]}],
                    # ?other touches face ?face of ?base (a face name of "faces")
        "direction_contacts": [{"atom": ["on", "?other", "?base"], "direction": "+z"}],
                    # ?other touches ?base on ?base's world side ?direction ("directions" name or axis)
        "orientation": [{"atom": ["isoriented", "?object", "?orientation"]}],
        "up_face": [{"atom": ["force", "?object", "?face"]}],       # that face points up
        "in_hand": [{"atom": ["oc", "?face", "?object", "hand"]}], # held, grasped at ?face
        "static": [{"atom": ["istable", "?object"]}]},               # fixed bodies
                    # (also static: bodies under "bodies.static", and objects that rest on nothing)
     "actions": {
        "pick":  {"kind": "pick", "object": "?obj", "grasp_face": "?obj-hand"},
        "place": {"kind": "place", "object": "?obj", "location": "?loc",
                  "object_face": "?obj-loc", "location_face": "?loc-obj",
                  "orientation": "?axis-obj"},
        "noop":  {"kind": "none"}}}

An action role is ``"?param"`` (the step's argument) or a literal name.  A
place's ``"placement"`` is ``"centered"`` (default: the object goes to the centre
of the face, which must be free there) or ``"free-spot"`` (the first free spot
of the face, centre first: a tray carrying several cups).  In a
place, ``object_face`` may be left out when ``orientation`` is given (the face
that orientation puts down), and ``location_face`` may be ``"up"`` or left out
(the location's face that points up when the step starts).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from ocplan.errors import InputError
from ocplan.files import read_json
from ocplan.pddl.ast import Domain

FORMAT = "ocplan-physics"
FILE_NAME = "physics.json"
AXES = ("+x", "-x", "+y", "-y", "+z", "-z")
KINDS = ("pick", "place", "none")
ROLES = {
    "pick": ("object", "location", "grasp_face", "object_face", "location_face"),
    "place": ("object", "location", "grasp_face", "object_face", "location_face", "orientation", "placement"),
    "none": (),
}
STATE_KEYS = {
    "face_contacts": ("base", "face", "other"),
    "direction_contacts": ("base", "direction", "other"),
    "orientation": ("object", "orientation"),
    "up_face": ("object", "face"),
    "in_hand": ("object", "face"),
    "static": ("object",),
}


@dataclass(frozen=True)
class Pattern:
    """A fact pattern: ``("oc", "?face", "?base", "?other")`` plus fixed role values."""

    atom: tuple[str, ...]
    fixed: tuple[tuple[str, str], ...] = ()

    def match(self, fact: tuple[str, ...]) -> dict[str, str] | None:
        if len(fact) != len(self.atom) or fact[0] != self.atom[0]:
            return None
        out = dict(self.fixed)
        for want, have in zip(self.atom[1:], fact[1:]):
            if want.startswith("?"):
                role = want[1:]
                if out.get(role, have) != have:
                    return None
                out[role] = have
            elif want != have:
                return None
        return out


@dataclass(frozen=True)
class ActionMeaning:
    kind: str
    roles: dict[str, str] = field(default_factory=dict)   # role -> "?param" or literal


@dataclass(frozen=True)
class StepMeaning:
    """One plan step read physically."""

    kind: str
    object: str | None = None
    location: str | None = None
    grasp_face: str | None = None      # face names, from the domain's vocabulary
    object_face: str | None = None
    location_face: str | None = None   # None: the location's upward face
    orientation: str | None = None
    placement: str = "centered"        # or "free-spot": anywhere free on the face


PLACEMENTS = ("centered", "free-spot")


@dataclass(frozen=True)
class PhysicsMapping:
    source: str
    faces: dict[str, str]
    directions: dict[str, str]
    orientations: dict[str, dict[str, str]]
    orientation_facts: Pattern | None
    abstract_objects: frozenset[str]
    static_types: frozenset[str]
    default_body: dict[str, Any]
    static_bodies: dict[str, dict[str, Any]]
    state: dict[str, tuple[Pattern, ...]]
    actions: dict[str, ActionMeaning]

    # ------------------------------------------------------------------ use

    def step_meaning(self, action: str, params: Iterable[str], args: Iterable[str]) -> StepMeaning:
        meaning = self.actions.get(action)
        if meaning is None:
            raise InputError(f"action {action!r} has no physical meaning declared", source=self.source)
        binding = dict(zip(params, args))

        def value(role: str) -> str | None:
            v = meaning.roles.get(role)
            if v is None:
                return None
            return binding[v[1:]] if v.startswith("?") else v

        loc_face = value("location_face")
        return StepMeaning(
            kind=meaning.kind, object=value("object"), location=value("location"),
            grasp_face=value("grasp_face"), object_face=value("object_face"),
            location_face=None if loc_face == "up" else loc_face, orientation=value("orientation"),
            placement=meaning.roles.get("placement", "centered"),
        )

    def face_axis(self, face: str) -> str:
        axis = self.faces.get(face)
        if axis is None:
            raise InputError(f"{face!r} is not a face name declared in \"faces\"", source=self.source)
        return axis

    def direction_axis(self, name: str) -> str:
        if name in AXES:
            return name
        axis = self.directions.get(name)
        if axis is None:
            raise InputError(f"{name!r} is not a direction declared in \"directions\"", source=self.source)
        return axis


# ---------------------------------------------------------------------- loading


def _fail(source: str, msg: str) -> InputError:
    return InputError(msg, source=source)


def _axis_table(source: str, key: str, table: Any) -> dict[str, str]:
    if not isinstance(table, dict):
        raise _fail(source, f"{key!r} must be an object mapping names to axes like \"+z\"")
    out = {}
    for name, axis in table.items():
        if axis not in AXES:
            raise _fail(source, f"{key}.{name}: {axis!r} is not an axis (expected one of {', '.join(AXES)})")
        out[str(name).lower()] = axis
    return out


def _pattern(source: str, where: str, spec: Any, roles: tuple[str, ...]) -> Pattern:
    if isinstance(spec, list):
        spec = {"atom": spec}
    if not isinstance(spec, dict) or not isinstance(spec.get("atom"), list) or not spec["atom"]:
        raise _fail(source, f"{where}: expected {{\"atom\": [predicate, term, ...]}}")
    atom = tuple(str(t).lower() for t in spec["atom"])
    fixed = tuple((k, str(v).lower()) for k, v in spec.items() if k != "atom")
    bound = {t[1:] for t in atom[1:] if t.startswith("?")} | {k for k, _ in fixed}
    missing = [r for r in roles if r not in bound]
    if missing:
        raise _fail(source, f"{where}: the pattern does not bind {', '.join('?' + m for m in missing)}")
    unknown = sorted(bound - set(roles))
    if unknown:
        raise _fail(source, f"{where}: unknown role(s) {', '.join(unknown)} (expected {', '.join(roles)})")
    return Pattern(atom, fixed)


def mapping_from_json(data: Any, source: str = "<physics>", domain: Domain | None = None) -> PhysicsMapping:
    """Check a parsed physics.json (against ``domain`` when given) and build the mapping."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise _fail(source, f"not a physics mapping (expected \"format\": \"{FORMAT}\")")
    faces = _axis_table(source, "faces", data.get("faces"))
    directions = _axis_table(source, "directions", data.get("directions", {}))
    orientations: dict[str, dict[str, str]] = {}
    for name, table in (data.get("orientations") or {}).items():
        if not isinstance(table, dict) or len(table) < 2:
            raise _fail(source, f"orientations.{name}: give at least two of axis -> face, e.g. {{\"-z\": \"under\", \"-y\": \"front\"}}")
        for axis, face in table.items():
            if axis not in AXES:
                raise _fail(source, f"orientations.{name}: {axis!r} is not an axis")
            if str(face).lower() not in faces:
                raise _fail(source, f"orientations.{name}: {face!r} is not a declared face")
        orientations[str(name).lower()] = {a: str(f).lower() for a, f in table.items()}
    ofacts = data.get("orientation_facts")
    orientation_facts = (_pattern(source, "orientation_facts", ofacts, ("direction", "orientation", "face"))
                         if ofacts is not None else None)
    abstract = frozenset(str(x).lower() for x in data.get("abstract_objects", ()))
    static_types = frozenset(str(x).lower() for x in data.get("static_types", ()))
    bodies = data.get("bodies", {}) or {}
    default_body = {"shape": "box", "size": [0.05, 0.05, 0.05], "mass": 0.1, **(bodies.get("default") or {})}
    static_bodies = {}
    for name, spec in (bodies.get("static") or {}).items():
        if not isinstance(spec, dict) or "size" not in spec or "position" not in spec:
            raise _fail(source, f"bodies.static.{name}: needs \"size\" and \"position\"")
        static_bodies[str(name).lower()] = spec
    state: dict[str, tuple[Pattern, ...]] = {}
    for key, specs in (data.get("state") or {}).items():
        if key not in STATE_KEYS:
            raise _fail(source, f"state.{key}: unknown key (expected {', '.join(STATE_KEYS)})")
        if not isinstance(specs, list):
            raise _fail(source, f"state.{key}: expected a list of patterns")
        state[key] = tuple(_pattern(source, f"state.{key}[{i}]", s, STATE_KEYS[key]) for i, s in enumerate(specs))
    actions: dict[str, ActionMeaning] = {}
    raw_actions = data.get("actions")
    if not isinstance(raw_actions, dict) or not raw_actions:
        raise _fail(source, "\"actions\" must map each action name to its meaning")
    for name, spec in raw_actions.items():
        name = str(name).lower()
        if not isinstance(spec, dict) or spec.get("kind") not in KINDS:
            raise _fail(source, f"actions.{name}: \"kind\" must be one of {', '.join(KINDS)}")
        kind = spec["kind"]
        roles = {k: str(v).lower() for k, v in spec.items() if k != "kind"}
        bad = sorted(set(roles) - set(ROLES[kind]))
        if bad:
            raise _fail(source, f"actions.{name}: unknown role(s) {', '.join(bad)} for a {kind}")
        if roles.get("placement", "centered") not in PLACEMENTS:
            raise _fail(source, f"actions.{name}.placement: expected one of {', '.join(PLACEMENTS)}")
        if kind in ("pick", "place") and "object" not in roles:
            raise _fail(source, f"actions.{name}: a {kind} needs \"object\"")
        if kind == "place" and "location" not in roles:
            raise _fail(source, f"actions.{name}: a place needs \"location\"")
        if kind == "place" and "object_face" not in roles and "orientation" not in roles:
            raise _fail(source, f"actions.{name}: a place needs \"object_face\" or \"orientation\"")
        if domain is not None:
            schema = domain.schema(name)
            if schema is None:
                raise _fail(source, f"actions.{name}: the domain {domain.name!r} has no action {name!r}")
            params = {p.name for p in schema.params}
            for role, v in roles.items():
                if role != "placement" and v.startswith("?") and v[1:] not in params:
                    raise _fail(source, f"actions.{name}.{role}: {v} is not a parameter of {name!r} "
                                        f"(parameters: {', '.join('?' + p.name for p in schema.params)})")
        actions[name] = ActionMeaning(kind, roles)
    if domain is not None:
        undeclared = [s.name for s in domain.schemas if s.name not in actions]
        if undeclared:
            raise _fail(source, f"no physical meaning for action(s) {', '.join(undeclared)} "
                                f"(declare them in \"actions\", with \"kind\": \"none\" for actions that move nothing)")
    return PhysicsMapping(source, faces, directions, orientations, orientation_facts, abstract, static_types,
                          default_body, static_bodies, state, actions)


def load_mapping(path: str | Path, domain: Domain | None = None) -> PhysicsMapping:
    return mapping_from_json(read_json(path, "physics mapping"), str(path), domain)


def find_mapping(domain_file: str | Path | None) -> Path | None:
    """``physics.json`` in the domain file's folder, or None."""
    if domain_file is None:
        return None
    p = Path(domain_file).parent / FILE_NAME
    return p if p.is_file() else None
