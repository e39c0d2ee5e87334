"""Exception hierarchy.  Every user-facing failure is an ``OcplanError``; the CLI
prints ``str(error)`` (one line, ``FILE:LINE:COL: error: ...`` where a position is
known; long names in the message shortened by ``shorten``) and exits with
``error.exit_code``.  Anything else escaping is a bug."""
from __future__ import annotations

from ocplan import exitcodes
from ocplan.records import Record

#: The longest name or snippet a message quotes whole (``shorten``).
SHORTEN_LIMIT = 60
#: The longest message ``str(error)`` prints (after the location).
MESSAGE_LIMIT = 1000


def shorten(text: str, limit: int = SHORTEN_LIMIT) -> str:
    """``text`` if it has at most ``limit`` characters, else ``limit`` characters:
    its beginning, ``...`` and its last few characters (so that a quoted name
    keeps its closing quote and a path its file name).  For quoting user input
    in messages: a million-character identifier must not make a million-byte line."""
    if len(text) <= limit:
        return text
    keep = max(limit - 3, 2)
    tail = keep // 3
    return text[:keep - tail] + "..." + (text[-tail:] if tail else "")


def _one_line(message: str) -> str:
    """A message as ``str(error)`` prints it: one line, every run of non-blank
    characters (a quoted name, a snippet) shortened, at most MESSAGE_LIMIT long."""
    if "\n" in message or "\r" in message:
        message = message.replace("\r\n", " ").replace("\n", " ").replace("\r", " ")
    if len(message) > SHORTEN_LIMIT:
        message = " ".join(shorten(word) for word in message.split(" "))
    return shorten(message, MESSAGE_LIMIT)


class Span(Record):
    """A position in a source file (1-based line and column)."""

    source: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.col}"


class OcplanError(Exception):
    """Base class of every error ocplan reports to a user."""

    exit_code = exitcodes.INPUT_ERROR

    def __init__(self, message: str, span: Span | None = None, source: str | None = None):
        super().__init__(message)
        self.message = message
        self.span = span
        self.source = source if source is not None else (span.source if span else None)

    def __str__(self) -> str:
        if self.span is not None:
            where = f"{self.span}: "
        elif self.source:
            where = f"{self.source}: "
        else:
            where = ""
        return f"{where}error: {_one_line(self.message)}"


class InputError(OcplanError):
    """A missing or unreadable file, a bad argument, a malformed data file."""


class PDDLError(OcplanError):
    """Base of the PDDL front end's errors."""


class PDDLSyntaxError(PDDLError):
    """The text is not well-formed PDDL (unbalanced parentheses, a bad section...)."""


class PDDLSemanticError(PDDLError):
    """Well-formed, but wrong: an undeclared name, a wrong arity, a type mismatch."""


class UnsupportedFeature(PDDLError):
    """Valid PDDL that ocplan does not support (e.g. :conditional-effects)."""

    exit_code = exitcodes.UNSUPPORTED


class PlanFormatError(OcplanError):
    """A plan file that cannot be read as an IPC plan."""
