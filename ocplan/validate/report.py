"""The human-readable (VAL-like) text of a validation report."""
from __future__ import annotations

from ocplan.validate.result import Reason, ValidationReport, atom_text


def format_report(report: ValidationReport) -> str:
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
