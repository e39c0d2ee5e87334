"""Tokenizer and reader: PDDL text -> nested s-expressions that remember where
they were written.  Everything is lower-cased here, once (PDDL is case-insensitive).

The reader refuses lists nested deeper than ``MAX_DEPTH`` (exit code 2, at
the first parenthesis too deep): the parser, the AST's ``str`` and the task
builders walk formulas recursively (a few Python frames per level, against
Python's default recursion limit of 1000), and the IPC domains nest at most 12
levels, so the limit protects them from a RecursionError on hostile input.  Printing a node (``repr``/``str``, ``render``) is iterative.
"""
from __future__ import annotations

import re

from ocplan.errors import PDDLSyntaxError, Span
from ocplan.records import Record


#: The deepest nesting of parentheses ``read`` accepts (real PDDL stays below 20;
#: at 256, the recursive ``str`` of ``ocplan.pddl.ast`` already fails).
MAX_DEPTH = 128


class Token(Record):
    text: str
    span: Span

    def __repr__(self) -> str:
        return self.text


class SList(Record):
    items: tuple["SExpr", ...]
    span: Span       # position of the opening parenthesis

    def __repr__(self) -> str:
        return render(self)

    __str__ = __repr__

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i):
        return self.items[i]


SExpr = Token | SList


def render(node: SExpr, limit: int | None = None) -> str:
    """The text of ``node`` as ``(a (b c))``, without recursion (any depth);
    with ``limit``, at most ``limit`` characters, ending in ``...`` when cut."""
    out: list[str] = []
    size = 0
    # A stack of iterators over the lists being written; ")" closes each.
    stack: list = [iter((node,))]
    while stack:
        item = next(stack[-1], None)
        if item is None:
            stack.pop()
            if stack:
                piece = ")"
            else:
                break
        elif isinstance(item, SList):
            stack.append(iter(item.items))
            piece = "("
        else:
            piece = item.text
        if out and piece != ")" and out[-1] != "(":
            out.append(" ")
            size += 1
        out.append(piece)
        size += len(piece)
        if limit is not None and size > limit:
            return "".join(out)[:max(limit - 3, 0)] + "..."
    return "".join(out)


# One token of a line: a parenthesis, a comment (to the end of the line) or a
# word.  A '?' always starts a new word: real domains write "(aircraft?a)".
# Whitespace between tokens is what finditer skips; ``\s`` is str.isspace.
_TOKEN = re.compile(r"[()]|;.*|[^\s();][^\s();?]*")


# An ASCII character that is neither printable nor whitespace (str.isspace):
# a line without one has only printable words.
_ODD_ASCII = re.compile(r"[^\x09-\x0d\x1c-\x7e]").search


def read(text: str, source: str = "<string>") -> list[SExpr]:
    """Parse ``text`` into its top-level s-expressions.

    Raises PDDLSyntaxError for an unbalanced parenthesis or a stray character.
    """
    # Line by line, so that a token's column is its match offset (lines end at
    # "\n" only, as a PDDL file's line numbers count them); the regular
    # expression scans the characters, this loop only sees tokens.
    stack: list[tuple[Span, list[SExpr]]] = []
    top: list[SExpr] = []
    items = top
    finditer = _TOKEN.finditer
    for line, text_line in enumerate(text.split("\n"), 1):
        # A line of printable ASCII and whitespace (most) is lower-cased and
        # checked at once; the others token by token, as they were written.
        plain = text_line.isascii() and not _ODD_ASCII(text_line)
        if plain:
            text_line = text_line.lower()
        for m in finditer(text_line):
            word = m.group()
            c = word[0]
            if c == "(":
                if len(stack) >= MAX_DEPTH:
                    raise PDDLSyntaxError(
                        f"parentheses nested more than {MAX_DEPTH} levels deep (the limit)",
                        Span(source, line, m.start() + 1))
                items = []
                stack.append((Span(source, line, m.start() + 1), items))
            elif c == ")":
                if not stack:
                    raise PDDLSyntaxError("unexpected ')' with no matching '('",
                                          Span(source, line, m.start() + 1))
                span, done = stack.pop()
                items = stack[-1][1] if stack else top
                items.append(SList(tuple(done), span))
            elif c != ";":
                if not plain:
                    if not word.isprintable():
                        raise PDDLSyntaxError(f"unexpected character {word!r}",
                                              Span(source, line, m.start() + 1))
                    word = word.lower()
                items.append(Token(word, Span(source, line, m.start() + 1)))
    if stack:
        raise PDDLSyntaxError("unbalanced parentheses: this '(' is never closed", stack[-1][0])
    return top
