"""Tokenizer and reader: PDDL text -> nested s-expressions that remember where
they were written.  Everything is lower-cased here, once (PDDL is case-insensitive).
"""
from __future__ import annotations

from ocplan.errors import PDDLSyntaxError, Span
from ocplan.records import Record


class Token(Record):
    text: str
    span: Span

    def __repr__(self) -> str:
        return self.text


class SList(Record):
    items: tuple["SExpr", ...]
    span: Span       # position of the opening parenthesis

    def __repr__(self) -> str:
        return "(" + " ".join(map(repr, self.items)) + ")"

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i):
        return self.items[i]


SExpr = Token | SList

_DELIMS = frozenset("();")


def read(text: str, source: str = "<string>") -> list[SExpr]:
    """Parse ``text`` into its top-level s-expressions.

    Raises PDDLSyntaxError for an unbalanced parenthesis or a stray character.
    """
    stack: list[tuple[Span, list[SExpr]]] = []
    top: list[SExpr] = []
    line, line_start = 1, 0
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            line_start = i + 1
            i += 1
        elif c.isspace():
            i += 1
        elif c == ";":
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif c == "(":
            stack.append((Span(source, line, i - line_start + 1), []))
            i += 1
        elif c == ")":
            if not stack:
                raise PDDLSyntaxError("unexpected ')' with no matching '('",
                                      Span(source, line, i - line_start + 1))
            span, items = stack.pop()
            node = SList(tuple(items), span)
            (stack[-1][1] if stack else top).append(node)
            i += 1
        else:
            # A '?' always starts a new word: real domains write "(aircraft?a)".
            j = i + 1
            while j < n and not text[j].isspace() and text[j] not in _DELIMS and text[j] != "?":
                j += 1
            word = text[i:j]
            if not word.isprintable():
                raise PDDLSyntaxError(f"unexpected character {word!r}",
                                      Span(source, line, i - line_start + 1))
            tok = Token(word.lower(), Span(source, line, i - line_start + 1))
            (stack[-1][1] if stack else top).append(tok)
            i = j
    if stack:
        raise PDDLSyntaxError("unbalanced parentheses: this '(' is never closed", stack[-1][0])
    return top
