"""The PDDL front end against hostile input (found by fuzzing): every mistake is
one line ``FILE[:LINE:COL]: error: ...`` with exit code 2 (never a traceback,
never exit 70, never a hang), on both readers of the solve command line (the
quick one of ``ocplan.entry`` and click's) and in ``ocplan validate``."""
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from ocplan import exitcodes
from ocplan.api import domain_names_beside, find_domain_file
from ocplan.errors import SHORTEN_LIMIT, InputError, PDDLSyntaxError, Span, shorten
from ocplan.files import MAX_INPUT_BYTES, read_text
from ocplan.pddl.sexpr import MAX_DEPTH, SList, Token, read, render

ROOT = Path(__file__).resolve().parent.parent.parent

DOMAIN = ("(define (domain d) (:requirements :strips)\n"
          "  (:predicates (p) (q))\n"
          "  (:action a :parameters () :precondition {pre} :effect (q)))\n")
PROBLEM = "(define (problem x) (:domain d) (:init (p))\n  (:goal {goal}))\n"


def nested(depth, inner):
    return "(and " * depth + inner + ")" * depth


def ocplan(*args, timeout=60):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.pop("OCPLAN_DEBUG", None)
    proc = subprocess.run([sys.executable, "-m", "ocplan", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, env=env)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert "internal error" not in proc.stderr, proc.stderr
    return proc


def one_error_line(proc, code=exitcodes.INPUT_ERROR):
    assert proc.returncode == code, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.endswith("\n"), proc.stderr
    assert ": error: " in proc.stderr, proc.stderr
    return proc.stderr[:-1]


# Both readers of ``ocplan solve``: a plain command line is read without click;
# a repeated option is left to click.
BOTH_READERS = pytest.mark.parametrize("extra", [[], ["-q", "-q"]], ids=["quick", "click"])


def write(tmp_path, pre="(p)", goal="(q)"):
    d = tmp_path / "domain.pddl"
    d.write_text(DOMAIN.format(pre=pre))
    p = tmp_path / "p.pddl"
    p.write_text(PROBLEM.format(goal=goal))
    return d, p


def column_of_paren(text, number):
    """(line, col) of the ``number``-th '(' at depth ``number`` (the first too deep)."""
    depth = 0
    line, start = 1, 0
    for i, c in enumerate(text):
        if c == "\n":
            line, start = line + 1, i + 1
        elif c == "(":
            depth += 1
            if depth == number:
                return line, i - start + 1
        elif c == ")":
            depth -= 1
    raise AssertionError("not that deep")


# --------------------------------------------------------------------------- 1. deep nesting

@pytest.mark.parametrize("where,depth", [("goal", 600), ("pre", 1000)])
def test_deep_nesting_is_refused_at_the_first_too_deep_parenthesis(tmp_path, where, depth):
    d, p = write(tmp_path, **{where: nested(depth, "(q)" if where == "goal" else "(p)")})
    bad = p if where == "goal" else d
    line, col = column_of_paren(bad.read_text(), MAX_DEPTH + 1)
    out = one_error_line(ocplan("solve", p, "-q"))
    assert out == (f"{bad}:{line}:{col}: error: parentheses nested more than {MAX_DEPTH} "
                   f"levels deep (the limit)")


def test_ten_thousand_parentheses(tmp_path):
    f = tmp_path / "deep.pddl"
    f.write_text("(" * 10_000 + ")" * 10_000)
    for args in (["parse", f], ["solve", f, "--domain", f], ["solve", f, "-d", f, "-q", "-q"]):
        assert one_error_line(ocplan(*args)).startswith(f"{f}:1:{MAX_DEPTH + 1}: error: ")


def test_the_deepest_accepted_nesting_works_end_to_end(tmp_path):
    """At the limit, everything after the reader (the recursive parser, the
    writer, instantiation, the search, validation) still copes."""
    depth = MAX_DEPTH - 3  # (define (:action or (:goal ... (p)
    d, p = write(tmp_path, pre=nested(depth, "(p)"), goal=nested(depth, "(q)"))
    plan = tmp_path / "p.plan"
    out = ocplan("solve", p, "-q", "--validate", "--plan-file", plan)
    assert out.returncode == 0 and out.stdout.startswith("(a)\n"), out.stderr
    assert ocplan("solve", p, "-q", "--optimal").returncode == 0
    assert ocplan("validate", plan).returncode == 0
    assert ocplan("parse", d).returncode == 0
    assert ocplan("parse", p, "--domain", d).returncode == 0


def test_reader_limit():
    assert read("(" * MAX_DEPTH + ")" * MAX_DEPTH)
    with pytest.raises(PDDLSyntaxError) as e:
        read("\n  " + "(" * (MAX_DEPTH + 1) + ")" * (MAX_DEPTH + 1), "f.pddl")
    assert str(e.value).startswith(f"f.pddl:2:{MAX_DEPTH + 3}: error: ")


def reference_read(text, source):
    """The reader written the obvious way, one character at a time: what
    ``read`` must give (nodes, spans, the first error's message)."""
    stack, top, line, col, i = [], [], 1, 1, 0
    while i < len(text):
        c = text[i]
        here = Span(source, line, col)
        if c == ";":  # a comment runs to the end of the line
            while i < len(text) and text[i] != "\n":
                i, col = i + 1, col + 1
            continue
        if c == "(":
            if len(stack) >= MAX_DEPTH:
                raise PDDLSyntaxError(
                    f"parentheses nested more than {MAX_DEPTH} levels deep (the limit)", here)
            stack.append((here, []))
        elif c == ")":
            if not stack:
                raise PDDLSyntaxError("unexpected ')' with no matching '('", here)
            span, items = stack.pop()
            (stack[-1][1] if stack else top).append(SList(tuple(items), span))
        elif not c.isspace():
            j = i + 1
            while j < len(text) and not text[j].isspace() and text[j] not in "();?":
                j += 1
            if not text[i:j].isprintable():
                raise PDDLSyntaxError(f"unexpected character {text[i:j]!r}", here)
            (stack[-1][1] if stack else top).append(Token(text[i:j].lower(), here))
            i, col = j, col + (j - i)
            continue
        line, col = (line + 1, 1) if c == "\n" else (line, col + 1)
        i += 1
    if stack:
        raise PDDLSyntaxError("unbalanced parentheses: this '(' is never closed", stack[-1][0])
    return top


def read_outcome(reader, text):
    try:
        return reader(text, "f.pddl")
    except PDDLSyntaxError as e:
        return str(e)


def same_nodes(a, b):
    """Equal, spans included (a node's == leaves its span out)."""
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    return len(a) == len(b) and all(
        type(x) is type(y) and x.span == y.span and (
            x.text == y.text if isinstance(x, Token) else same_nodes(x.items, y.items))
        for x, y in zip(a, b))


def test_the_reader_agrees_with_a_character_by_character_reference():
    rng = random.Random(0)
    # Parentheses, comments, '?', the whitespace str.isspace knows beyond ASCII,
    # control and non-ASCII characters, upper case.
    alphabet = "()()?;;  \t\n\n\r\x0b\x0c\x1c\x85\xa0\u2028aB?-:\x00\x07\xe9"
    for _ in range(20_000):
        text = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 40)))
        assert same_nodes(read_outcome(read, text), read_outcome(reference_read, text)), text
    for path in sorted((ROOT / "domains").rglob("*.pddl"))[:40]:
        text = path.read_text()
        assert same_nodes(read_outcome(read, text), read_outcome(reference_read, text)), path
    deep = "(" * (MAX_DEPTH + 1)
    assert read_outcome(read, deep) == read_outcome(reference_read, deep)


def test_printing_a_node_never_recurses():
    span = read("(x)")[0].span
    node = Token("p", span)
    for _ in range(100_000):  # deeper than any reader allows: built by hand
        node = SList((Token("and", span), node), span)
    text = repr(node)
    assert text.startswith("(and (and ") and text.endswith(" p" + ")" * 100_000)
    assert str(node) == text
    short = render(node, limit=40)
    assert short.endswith("...") and len(short) <= 40
    assert repr(read("(a (b c) () (d))")[0]) == "(a (b c) () (d))"
    assert render(read("(a (b c) d)")[0], limit=100) == "(a (b c) d)"


# --------------------------------------------------------------------------- 2. long names

def test_shorten():
    assert shorten("abc") == "abc"
    assert shorten("x" * SHORTEN_LIMIT) == "x" * SHORTEN_LIMIT
    s = shorten("'" + "y" * 10**6 + "'")
    assert len(s) == SHORTEN_LIMIT and "..." in s and s.startswith("'yyy") and s.endswith("y'")
    assert len(shorten("z" * 500, 20)) == 20


def test_error_messages_shorten_long_names():
    name = "n" * 10**6
    e = InputError(f"in domain {name!r}: undeclared predicate {name!r}", source="d.pddl")
    assert len(str(e)) < 200 and str(e).count("...") == 2
    assert str(InputError("a\nb", source="f")) == "f: error: a b"  # one line, always
    many = InputError(" ".join(["word"] * 100_000))
    assert len(str(many)) <= 1100


@BOTH_READERS
def test_a_million_character_identifier_gives_a_short_line(tmp_path, extra):
    d, p = write(tmp_path, goal="(" + "z" * 10**6 + ")")
    out = one_error_line(ocplan("solve", p, *extra))
    assert len(out) < len(str(p)) + 200 and "undeclared predicate" in out and "..." in out


# --------------------------------------------------------------------------- 3. encoding

def test_invalid_utf8_says_line_and_column(tmp_path):
    d, p = write(tmp_path)
    p.write_bytes(b"(define (problem x) (:domain d)\n  (:init (p)) ; \xc3\xa9t\xc3\xa9\n"
                  b"  (:goal (q\xff)))\n")
    out = one_error_line(ocplan("solve", p))
    assert out == f"{p}:3:12: error: not a text file: invalid UTF-8 (byte 0xff)"
    with pytest.raises(InputError) as e:
        read_text(p, "PDDL")
    assert (e.value.span.line, e.value.span.col) == (3, 12)


def test_columns_count_characters_before_the_bad_byte(tmp_path):
    f = tmp_path / "f.pddl"
    f.write_bytes("(é ü".encode() + b" \x80")
    with pytest.raises(InputError) as e:
        read_text(f, "PDDL")
    assert str(e.value).startswith(f"{f}:1:6: error: ")


@BOTH_READERS
def test_a_byte_order_mark_is_accepted(tmp_path, extra):
    d, p = write(tmp_path)
    d.write_bytes(b"\xef\xbb\xbf" + d.read_bytes())
    p.write_bytes(b"\xef\xbb\xbf" + p.read_bytes())
    out = ocplan("solve", p, "-q", *extra)
    assert out.returncode == 0 and out.stdout.startswith("(a)\n"), out.stderr
    assert read_text(p, "PDDL").startswith("(define")
    # positions after a byte-order mark are those of the text
    p.write_bytes(b"\xef\xbb\xbf(define (problem x) (:domain d) (:init (p)) (:goal (r)))")
    assert one_error_line(ocplan("solve", p, *extra)).startswith(f"{p}:1:")


# --------------------------------------------------------------------------- 4. not a regular file

@BOTH_READERS
def test_a_directory_is_one_line(tmp_path, extra):
    d, p = write(tmp_path)
    folder = tmp_path / "sub"
    folder.mkdir()
    assert one_error_line(ocplan("solve", folder, *extra)) == \
        f"{folder}: error: is a directory, not a file (for PROBLEM)"
    assert one_error_line(ocplan("solve", p, "--domain", folder, *extra)) == \
        f"{folder}: error: is a directory, not a file (for --domain)"
    assert one_error_line(ocplan("solve", p, "--plan-file", folder, *extra)).startswith(
        f"{folder}: error: is a directory")


def test_validate_refuses_a_directory_in_one_line(tmp_path):
    d, p = write(tmp_path)
    plan = tmp_path / "p.plan"
    assert ocplan("solve", p, "-q", "--plan-file", plan).returncode == 0
    for args in ([tmp_path], [plan, "--domain", tmp_path], [plan, "--problem", tmp_path]):
        assert one_error_line(ocplan("validate", *args)).startswith(
            f"{tmp_path}: error: is a directory")
    assert one_error_line(ocplan("validate", plan, "--render", plan)) == \
        f"{plan}: error: is not a directory (for --render)"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes")
@BOTH_READERS
def test_a_fifo_is_refused_without_opening_it(tmp_path, extra):
    d, p = write(tmp_path)
    fifo = tmp_path / "pipe.pddl"
    os.mkfifo(fifo)
    expected = f"{fifo}: error: is a named pipe (FIFO), not a "
    assert one_error_line(ocplan("solve", p, "--domain", fifo, *extra, timeout=20)) == \
        expected + "PDDL file"
    assert one_error_line(ocplan("solve", fifo, "--domain", d, *extra, timeout=20)) == \
        expected + "PDDL file"
    assert one_error_line(ocplan("solve", fifo, *extra, timeout=20)) == expected + "problem file"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes")
def test_validate_never_waits_on_a_fifo(tmp_path):
    d, p = write(tmp_path)
    plan = tmp_path / "p.plan"
    assert ocplan("solve", p, "-q", "--plan-file", plan).returncode == 0
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert one_error_line(ocplan("validate", fifo, timeout=20)) == \
        f"{fifo}: error: is a named pipe (FIFO), not a plan file"
    for option in ("--domain", "--problem"):
        one_error_line(ocplan("validate", plan, option, fifo, timeout=20))


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
@BOTH_READERS
def test_a_device_is_refused(tmp_path, extra):
    d, p = write(tmp_path)
    assert one_error_line(ocplan("solve", p, "--domain", "/dev/zero", *extra, timeout=20)) == \
        "/dev/zero: error: is a device, not a PDDL file"


@BOTH_READERS
def test_a_file_beyond_the_size_limit_is_refused(tmp_path, extra):
    d, p = write(tmp_path)
    with open(d, "r+b") as f:  # sparse: no 64 MiB written
        f.truncate(MAX_INPUT_BYTES + 1)
    out = one_error_line(ocplan("solve", p, *extra))
    assert out.startswith(f"{d}: error: PDDL file too large (") and "64 MiB" in out


def test_a_file_at_the_size_limit_is_read(tmp_path):
    f = tmp_path / "big.pddl"
    f.write_bytes(b"(define (domain d))" + b" " * (MAX_INPUT_BYTES - 19))
    assert os.path.getsize(f) == MAX_INPUT_BYTES
    assert read_text(f, "PDDL").startswith("(define")


# --------------------------------------------------------------------------- 5. IPC-2004 names

def test_ipc2004_layout_finds_pnn_domain(tmp_path):
    (tmp_path / "p01-domain.pddl").write_text(DOMAIN.format(pre="(p)"))
    problem = tmp_path / "p01-airport1-p1.pddl"
    problem.write_text(PROBLEM.format(goal="(q)"))
    assert find_domain_file(problem) == str(tmp_path / "p01-domain.pddl")
    out = ocplan("solve", problem, "-q")
    assert out.returncode == 0 and out.stdout == "(a)\n; cost = 1 (unit cost)\n", out.stderr
    # psr's layout too, and domain.pddl still comes first
    psr = tmp_path / "p01-s2-n1-l2-f50.pddl"
    psr.write_text(PROBLEM.format(goal="(q)"))
    assert find_domain_file(psr) == str(tmp_path / "p01-domain.pddl")
    (tmp_path / "domain.pddl").write_text(DOMAIN.format(pre="(p)"))
    assert find_domain_file(problem) == str(tmp_path / "domain.pddl")


def test_domain_names_beside():
    assert domain_names_beside("p01.pddl") == [
        "domain.pddl", "domain_p01.pddl", "p01-domain.pddl", "domain-p01.pddl"]
    assert domain_names_beside("p07-airport2-p7.pddl")[-3:] == [
        "domain_p07.pddl", "p07-domain.pddl", "domain-p07.pddl"]
    assert "p01-domain.pddl" not in domain_names_beside("p01-domain.pddl")  # never itself
    assert len(domain_names_beside("prob-x.pddl")) == 4  # only pNN- prefixes
    assert len(domain_names_beside("p-x.pddl")) == 4


def test_no_domain_found_names_what_was_tried(tmp_path):
    problem = tmp_path / "p03-x.pddl"
    problem.write_text("(define (problem x) (:domain nowhere) (:init) (:goal (and)))")
    out = one_error_line(ocplan("solve", problem))
    assert "p03-domain.pddl" in out and "--domain" in out
