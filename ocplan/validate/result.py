"""Result types of plan validation, shared by the symbolic check and the physics
replay, and their human-readable (VAL-like) text (``format_report``).

Plain data only (no numpy), so the symbolic path stays cheap to import.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

from ocplan import exitcodes

GroundAtom = tuple[str, ...]  # ("on", "a", "b"); equality is ("=", "a", "b")


class Reason(enum.Enum):
    # symbolic
    UNKNOWN_ACTION = "unknown-action"
    UNKNOWN_OBJECT = "unknown-object"
    WRONG_ARITY = "wrong-arity"
    WRONG_TYPE = "wrong-type"
    INAPPLICABLE = "unsatisfied-precondition"
    GOAL_NOT_REACHED = "goal-not-satisfied"
    UNDEFINED_VALUE = "undefined-function-value"   # a step's cost term has no value in the init
    # physical
    GEOMETRY = "geometry"
    FORCE = "force"
    PHYSICS_FAILURE = "physics-failure"   # the scene cannot be built or replayed


# A plan that names an action or object the domain does not know, or calls an
# action with the wrong number of arguments, is a mismatch between the input
# files rather than a wrong plan: the CLI reports it as an input error (exit 2).
INPUT_REASONS = frozenset({Reason.UNKNOWN_ACTION, Reason.UNKNOWN_OBJECT, Reason.WRONG_ARITY})


def atom_text(atom: GroundAtom) -> str:
    return "(" + " ".join(atom) + ")"


@dataclass(frozen=True)
class UnsatisfiedCondition:
    """A false compound condition (or, imply, exists, a negated formula...), ground
    as far as its free variables go and written as in the domain, with the values
    of the ``forall`` variables whose instance it is (empty outside a ``forall``)."""

    text: str                                   # "(imply (boarded p1) (at p1 f2))"
    binding: tuple[tuple[str, str], ...] = ()   # (("p", "p1"),)

    def __str__(self) -> str:
        if not self.binding:
            return self.text
        return self.text + " [" + ", ".join(f"?{v} = {o}" for v, o in self.binding) + "]"


@dataclass(frozen=True)
class SymbolicResult:
    valid: bool
    steps_checked: int                     # steps applied successfully
    cost: float                            # summed action costs of the applied steps
    reason: Reason | None = None
    failed_step: int | None = None         # 1-based; None when valid or when the goal failed
    action: str | None = None              # the failing step as written
    line: int | None = None                # its line in the plan file, if known
    message: str = ""
    unsatisfied: tuple[tuple[GroundAtom, bool], ...] = ()  # (atom, required truth value)
    conditions: tuple[UnsatisfiedCondition, ...] = ()      # false compound conditions (ADL)
    final_state: frozenset[GroundAtom] = frozenset()
    warnings: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return self.valid

    def unsatisfied_text(self) -> list[str]:
        """The unsatisfied literals, then the false compound conditions."""
        return [atom_text(a) if truth else f"(not {atom_text(a)})" for a, truth in self.unsatisfied] + \
            [str(c) for c in self.conditions]

    def to_json(self) -> dict[str, Any]:
        return {
            "valid": self.valid,
            "failed_step": self.failed_step,
            "action": self.action,
            "reason": self.reason.value if self.reason else None,
            "message": self.message,
            "unsatisfied": self.unsatisfied_text(),
            "cost": _num(self.cost),
            "steps_checked": self.steps_checked,
            "warnings": list(self.warnings),
        }


@dataclass(frozen=True)
class CheckOutcome:
    """One physical test of one step (e.g. "grasp-face-free")."""

    name: str
    kind: str          # "geometry" or "force"
    ok: bool
    message: str = ""
    value: float | None = None   # the measured figure, e.g. a displacement in metres


@dataclass(frozen=True)
class StepPhysics:
    step: int                  # 1-based
    action: str
    kind: str                  # "pick", "place" or "other"
    checks: tuple[CheckOutcome, ...] = ()
    max_displacement_m: float = 0.0
    max_rotation_rad: float = 0.0
    image: str | None = None   # path of the rendered PNG, if any

    @property
    def geometric_ok(self) -> bool:
        return all(c.ok for c in self.checks if c.kind == "geometry")

    @property
    def force_ok(self) -> bool:
        return all(c.ok for c in self.checks if c.kind == "force")

    @property
    def ok(self) -> bool:
        return self.geometric_ok and self.force_ok

    def first_failure(self) -> CheckOutcome | None:
        for c in self.checks:
            if not c.ok:
                return c
        return None

    def to_json(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "action": self.action,
            "kind": self.kind,
            "geometric": self.geometric_ok,
            "force": self.force_ok,
            "max_displacement_m": _num(self.max_displacement_m),
            "max_rotation_rad": _num(self.max_rotation_rad),
            "checks": [
                {"name": c.name, "kind": c.kind, "ok": c.ok, "message": c.message, "value": _num(c.value)}
                for c in self.checks
            ],
            **({"image": self.image} if self.image else {}),
        }


@dataclass(frozen=True)
class PhysicsResult:
    valid: bool
    steps: tuple[StepPhysics, ...] = ()
    reason: Reason | None = None
    failed_step: int | None = None
    action: str | None = None
    check: str | None = None
    message: str = ""
    max_displacement_m: float = 0.0     # over all replayed steps
    scene_source: str = ""              # "scene file PATH" or "symbolic initial state"
    seconds: float = 0.0
    filmstrip: str | None = None

    def __bool__(self) -> bool:
        return self.valid

    def to_json(self) -> dict[str, Any]:
        return {
            "valid": self.valid,
            "failed_step": self.failed_step,
            "action": self.action,
            "check": self.check,
            "reason": self.reason.value if self.reason else None,   # geometry / force / ...
            "message": self.message,
            "max_displacement_m": _num(self.max_displacement_m),
            "scene": self.scene_source,
            "seconds": round(self.seconds, 4),
            "steps": [s.to_json() for s in self.steps],
            **({"filmstrip": self.filmstrip} if self.filmstrip else {}),
        }


@dataclass(frozen=True)
class ValidationReport:
    symbolic: SymbolicResult
    physics: PhysicsResult | None = None
    plan_source: str = ""
    domain_source: str = ""
    problem_source: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        return self.symbolic.valid and (self.physics is None or self.physics.valid)

    def __bool__(self) -> bool:
        return self.valid

    @property
    def exit_code(self) -> int:
        if self.symbolic.reason in INPUT_REASONS:
            return exitcodes.INPUT_ERROR
        return exitcodes.SUCCESS if self.valid else exitcodes.PLAN_INVALID

    def to_json(self) -> dict[str, Any]:
        out = {
            "valid": self.valid,
            "plan": self.plan_source,
            "domain": self.domain_source,
            "problem": self.problem_source,
            "symbolic": self.symbolic.to_json(),
            "physics": self.physics.to_json() if self.physics is not None else None,
        }
        return out

    def text(self) -> str:
        """The full VAL-like report."""
        return format_report(self)

    def summary(self) -> str:
        """One or two lines: the verdict of each check that ran."""
        sym = self.symbolic
        if sym.valid:
            out = [f"; validation: symbolic VALID (value {sym.cost:g}, {sym.steps_checked} steps)"]
        elif sym.failed_step is None:
            out = [f"; validation: symbolic INVALID: {sym.message}"]
        else:
            out = [f"; validation: symbolic INVALID at step {sym.failed_step} {sym.action}: {sym.message}"]
        ph = self.physics
        if ph is not None:
            if ph.valid:
                out.append(f"; validation: physics VALID (max displacement {ph.max_displacement_m * 1000:.3f} mm, "
                           f"{ph.seconds:.2f} s)")
            else:
                out.append(f"; validation: physics INVALID at step {ph.failed_step} {ph.action}: "
                           f"{ph.check}: {ph.message}")
        return "\n".join(out)


def _num(x: float | None) -> float | None:
    if x is None:
        return None
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return int(x)
    return float(f"{x:.6g}") if isinstance(x, float) else x


# --------------------------------------------------------------------------- report text

def format_report(report: ValidationReport) -> str:
    """The full VAL-like report (``ValidationReport.text``)."""
    sym = report.symbolic
    out: list[str] = []
    if report.plan_source:
        out.append(f"Checking plan: {report.plan_source}")
    if report.domain_source or report.problem_source:
        out.append(f"Domain: {report.domain_source}   Problem: {report.problem_source}")
    out.append("")
    out.append("Symbolic check:")
    if sym.valid:
        out.append("  Plan executed successfully - checking goal")
        out.append("  Plan valid")
        out.append(f"  Final value: {sym.cost:g}   ({sym.steps_checked} steps)")
    elif sym.reason is Reason.GOAL_NOT_REACHED:
        out.append("  Plan executed successfully - checking goal")
        out.append("  Goal not satisfied")
        out.append("  Plan invalid")
        out.append("")
        out.append("  Plan Repair Advice:")
        out.append("  The goal is not satisfied")
        out.extend(_advice(sym.unsatisfied, sym.conditions))
    else:
        where = f" (line {sym.line})" if sym.line else ""
        out.append(f"  Plan failed at step {sym.failed_step}{where}: {sym.action}")
        out.append(f"  {sym.message}")
        if sym.reason is Reason.INAPPLICABLE:
            out.append("")
            out.append("  Plan Repair Advice:")
            out.append(f"  {sym.action} has an unsatisfied precondition at step {sym.failed_step}")
            out.extend(_advice(sym.unsatisfied, sym.conditions))
        out.append("  Plan invalid")
    for w in sym.warnings:
        out.append(f"  warning: {w}")

    phys = report.physics
    if phys is not None:
        out.append("")
        out.append(f"Physics replay (PyBullet, scene from {phys.scene_source}):")
        for s in phys.steps:
            geo = "ok" if s.geometric_ok else "FAIL"
            frc = "ok" if s.force_ok else "FAIL"
            line = (f"  {s.step:3d} {s.action:<48s} geometry {geo:4s} force {frc:4s}"
                    f" max drift {s.max_displacement_m * 1000:7.3f} mm")
            out.append(line)
            for c in s.checks:
                if not c.ok:
                    out.append(f"        {c.kind} check {c.name!r} failed: {c.message}")
        if phys.valid:
            out.append(f"  Physically consistent: every step geometric and force consistent "
                       f"(max displacement {phys.max_displacement_m * 1000:.3f} mm)")
        else:
            where = f" at step {phys.failed_step} {phys.action}" if phys.failed_step else ""
            out.append(f"  Physically inconsistent{where}: {phys.message}")
        if phys.filmstrip:
            out.append(f"  Filmstrip: {phys.filmstrip}")
    out.append("")
    out.append("Result: " + ("VALID" if report.valid else "INVALID"))
    return "\n".join(out) + "\n"


def _advice(unsat, conditions=()) -> list[str]:
    lines = [f"(Set {atom_text(a)} to {'true' if t else 'false'})" for a, t in unsat]
    lines += [f"(Make {c} true)" for c in conditions]
    if len(lines) == 1:
        return ["  " + lines[0]]
    out = ["  (Follow each of:"]
    for i, ln in enumerate(lines):
        out.append(("      " if i == 0 else "      and ") + ln)
    out.append("  )")
    return out
