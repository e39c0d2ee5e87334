"""Tokenizer and reader: PDDL text -> nested s-expressions that remember where
they were written.  Everything is lower-cased here, once (PDDL is case-insensitive).

The reader refuses lists nested deeper than ``MAX_DEPTH`` (exit code 2, at
the first parenthesis too deep): the parser, the AST's ``str`` and the task
builders walk formulas recursively (a few Python frames per level, against
Python's default recursion limit of 1000), and the IPC domains nest at most 12
levels, so the limit protects them from a RecursionError on hostile input.  Printing a node (``repr``/``str``, ``render``) is iterative.
"""
from __future__ import annotations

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

_DELIMS = frozenset("();")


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
            if len(stack) >= MAX_DEPTH:
                raise PDDLSyntaxError(
                    f"parentheses nested more than {MAX_DEPTH} levels deep (the limit)",
                    Span(source, line, i - line_start + 1))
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
