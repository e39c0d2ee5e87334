"""Reading and writing IPC plan files.

Accepted syntax (what VAL accepts, docs/validation.md section 1)::

    ; domain: ../domains/oc/domain.pddl     <- optional header written by ocplan
    ; problem: paper-16.pddl
    (pick left d c right right left)        ; a trailing comment is fine
    0: (PLACE Left D TM Right On Left) [1]  <- step number and duration are ignored
    ; cost = 16 (unit cost)

* ``;`` starts a comment that runs to the end of the line, anywhere.
* Names are case-insensitive and lower-cased.  A name starts with a letter or
  ``_`` and continues with letters, digits, ``_`` or ``-``.
* Steps may be written on one line each (the usual form) or spread over lines;
  each step keeps the line and column of its ``(``.
* A leading ``N:`` only orders nothing: steps are sequential in file order.
* A line starting with the word ``time`` (VAL's planner-time token) is ignored.

The header comments ``; domain: PATH`` and ``; problem: PATH`` name the files
the plan belongs to.  A relative path is relative to the plan file's folder.
"""
from __future__ import annotations

import os
import re
from collections.abc import Iterable, Sequence
TYPE_CHECKING = False
if TYPE_CHECKING:  # typing costs 4.5 ms at start-up; annotations only need it for checkers
    from typing import Any

from ocplan.errors import InputError, PlanFormatError, Span
from ocplan.files import read_text
from ocplan.records import Record

HEADER_DOMAIN = "domain"
HEADER_PROBLEM = "problem"

# Patterns compiled when a plan is read (``re`` caches them), not at import:
# ``ocplan solve`` imports this module only to write a plan.
_NAME = r"[A-Za-z_][A-Za-z0-9_\-]*"
_NUMBER = r"[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?"
_HEADER = r"^\s*(domain|problem)\s*[:=]\s*(\S.*?)\s*$"   # re.IGNORECASE
_COST = r"^\s*cost\s*=\s*([0-9]+(?:\.[0-9]+)?)"          # re.IGNORECASE


class PlanEntry(Record):
    """One step of a plan as read from a file."""

    action: str
    args: tuple[str, ...]
    line: int
    col: int
    text: str  # the step as written, e.g. "(PICK a b)"

    def __str__(self) -> str:
        return "(" + " ".join((self.action, *self.args)) + ")"


class PlanFile(Record):
    """A parsed plan file: its steps and what its comments say."""

    steps: tuple[PlanEntry, ...]
    source: str = "<plan>"
    domain_file: str | None = None   # from the header, resolved against the plan's folder
    problem_file: str | None = None
    cost: float | None = None        # from a "; cost = N" line, if any

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self):
        return iter(self.steps)


# --------------------------------------------------------------------------- reading


def _tokens(text: str, source: str):
    """The tokens (kind, value, line, col), kind in ( ) : [ ] name number, and the
    comments as (line, text) pairs."""
    comments: list[tuple[int, str]] = []
    toks: list[tuple[str, str, int, int]] = []
    depth = 0  # open parentheses, so a step may span lines
    name_match, number_match = re.compile(_NAME).match, re.compile(_NUMBER).match
    for lineno, raw in enumerate(text.splitlines(), start=1):
        code, sep, comment = raw.partition(";")
        if sep:
            comments.append((lineno, comment))
        stripped = code.lstrip()
        if depth == 0 and re.match(r"time\b", stripped, re.IGNORECASE):
            continue  # VAL's "time <float>" line
        i = 0
        n = len(code)
        while i < n:
            ch = code[i]
            if ch.isspace():
                i += 1
                continue
            col = i + 1
            if ch in "():[]":
                depth += (ch == "(") - (ch == ")")
                toks.append((ch, ch, lineno, col))
                i += 1
                continue
            m = name_match(code, i)
            if m:
                toks.append(("name", m.group(0), lineno, col))
                i = m.end()
                continue
            m = number_match(code, i)
            if m:
                toks.append(("number", m.group(0), lineno, col))
                i = m.end()
                continue
            raise PlanFormatError(f"unexpected character {ch!r}", Span(source, lineno, col))
    return toks, comments


def parse_plan(text: str, source: str = "<plan>", base_dir: str | os.PathLike | None = None) -> PlanFile:
    """Parse the text of a plan file.  ``base_dir`` resolves relative header paths."""
    toks, comments = _tokens(text, source)
    lines = text.splitlines()
    steps: list[PlanEntry] = []
    i = 0
    n = len(toks)

    def err(msg: str, tok=None) -> PlanFormatError:
        if tok is None:
            last_line = max(1, len(lines))
            return PlanFormatError(msg, Span(source, last_line, len(lines[-1]) + 1 if lines else 1))
        return PlanFormatError(msg, Span(source, tok[2], tok[3]))

    while i < n:
        tok = toks[i]
        if tok[0] == "number":  # optional "N:" time stamp, used for nothing but syntax
            if i + 1 < n and toks[i + 1][0] == ":":
                i += 2
                if i >= n or toks[i][0] != "(":
                    raise err("expected '(' after the step number", toks[i] if i < n else None)
                tok = toks[i]
            else:
                raise err(f"unexpected number {tok[1]!r} (expected '(' to start a step)", tok)
        if tok[0] != "(":
            raise err(f"unexpected {tok[1]!r} (expected '(' to start a step)", tok)
        open_tok = tok
        i += 1
        if i >= n:
            raise err("unclosed '(' at end of file", open_tok)
        if toks[i][0] != "name":
            raise err("expected an action name after '('", toks[i])
        action = toks[i][1].lower()
        i += 1
        args: list[str] = []
        while i < n and toks[i][0] in ("name", "number"):
            if toks[i][0] == "number":
                raise err(f"expected an object name, found the number {toks[i][1]!r}", toks[i])
            args.append(toks[i][1].lower())
            i += 1
        if i >= n:
            raise err(f"unclosed '(' of step {action!r}", open_tok)
        close_tok = toks[i]
        if close_tok[0] != ")":
            raise err(f"unexpected {close_tok[1]!r} in step {action!r} (expected a name or ')')", close_tok)
        i += 1
        # optional "[duration]"
        if i < n and toks[i][0] == "[":
            if i + 2 < n and toks[i + 1][0] == "number" and toks[i + 2][0] == "]":
                i += 3
            else:
                raise err("malformed duration (expected '[NUMBER]')", toks[i])
        steps.append(PlanEntry(action, tuple(args), open_tok[2], open_tok[3],
                               _step_text(lines, open_tok, close_tok)))

    domain_file = problem_file = None
    cost = None
    header_match = re.compile(_HEADER, re.IGNORECASE).match
    cost_match = re.compile(_COST, re.IGNORECASE).match
    for lineno, comment in comments:
        m = header_match(comment)
        if m:
            value = _resolve(m.group(2), base_dir)
            if m.group(1).lower() == HEADER_DOMAIN:
                domain_file = domain_file or value
            else:
                problem_file = problem_file or value
            continue
        m = cost_match(comment)
        if m and cost is None:
            cost = float(m.group(1))
    return PlanFile(tuple(steps), source, domain_file, problem_file, cost)


def _step_text(lines: list[str], open_tok, close_tok) -> str:
    if open_tok[2] == close_tok[2]:
        return lines[open_tok[2] - 1][open_tok[3] - 1 : close_tok[3]]
    parts = [lines[open_tok[2] - 1][open_tok[3] - 1 :].split(";")[0].strip()]
    for ln in range(open_tok[2] + 1, close_tok[2]):
        parts.append(lines[ln - 1].split(";")[0].strip())
    parts.append(lines[close_tok[2] - 1][: close_tok[3]].strip())
    return " ".join(p for p in parts if p)


def _resolve(path: str, base_dir: str | os.PathLike | None) -> str:
    p = os.path.expanduser(path)
    if not os.path.isabs(p) and base_dir is not None:
        p = os.path.join(base_dir, p)
    return p


def read_plan_file(path: str | os.PathLike) -> PlanFile:
    """Read and parse a plan file; a missing or unreadable file is an ``InputError``."""
    p = os.fspath(path)
    return parse_plan(read_text(p, "plan"), p, base_dir=os.path.dirname(p))


# --------------------------------------------------------------------------- writing


def _step_parts(step: Any) -> tuple[str, tuple[str, ...]]:
    """Accept PlanEntry, search.result.PlanStep, or a (name, arg, ...) sequence."""
    if hasattr(step, "action") and hasattr(step, "args"):
        return str(step.action), tuple(str(a) for a in step.args)
    if isinstance(step, str):
        return step, ()
    seq = list(step)
    return str(seq[0]), tuple(str(a) for a in seq[1:])


def _cost_text(cost: float | int) -> str:
    if isinstance(cost, float) and cost.is_integer():
        cost = int(cost)
    return str(cost)


def format_plan(
    steps: Iterable[Any],
    cost: float | int,
    unit_cost: bool,
    domain_file: str | os.PathLike | None = None,
    problem_file: str | os.PathLike | None = None,
) -> str:
    """The IPC text of a plan, as ``ocplan solve`` prints it.

    One ``(action arg ...)`` per line in lower case, then
    ``; cost = N (unit cost)`` or ``; cost = N (general cost)``.  When the
    domain and problem files are given, the text starts with the header lines
    ``; domain: PATH`` and ``; problem: PATH`` that ``ocplan validate PLAN``
    reads back (paths are written as given)."""
    out: list[str] = []
    if domain_file is not None:
        out.append(f"; {HEADER_DOMAIN}: {domain_file}")
    if problem_file is not None:
        out.append(f"; {HEADER_PROBLEM}: {problem_file}")
    for step in steps:
        action, args = _step_parts(step)
        out.append("(" + " ".join((action, *args)).lower() + ")")
    out.append(f"; cost = {_cost_text(cost)} ({'unit' if unit_cost else 'general'} cost)")
    return "\n".join(out) + "\n"


def write_plan_file(
    path: str | os.PathLike,
    steps: Sequence[Any],
    cost: float | int,
    unit_cost: bool,
    domain_file: str | os.PathLike | None = None,
    problem_file: str | os.PathLike | None = None,
    overwrite: bool = False,
) -> None:
    """Write a plan file whose header names the domain and problem files.

    Header paths are written relative to the plan file's folder when both lie
    on the same drive, so a checkout can move.  An existing file is kept
    (``InputError``) unless ``overwrite`` is true."""
    p = os.fspath(path)
    if os.path.exists(p) and not overwrite:
        raise InputError("plan file already exists (not overwritten)", source=p)
    folder = os.path.dirname(os.path.realpath(p))

    def rel(f):
        if f is None:
            return None
        try:
            return os.path.relpath(os.path.realpath(f), folder)
        except ValueError:
            return os.path.realpath(f)

    text = format_plan(steps, cost, unit_cost, rel(domain_file), rel(problem_file))
    try:
        with open(p, "w", encoding="utf-8") as out:
            out.write(text)
    except OSError as e:
        raise InputError(f"cannot write plan file: {e.strerror}", source=p) from None
