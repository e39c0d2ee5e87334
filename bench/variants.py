"""Rewrite a PDDL task without changing it: the writings of the metamorphic benchmark.

    python bench/variants.py DOMAIN PROBLEM OUT_DIR [--seed S]

writes OUT_DIR/<variant>/domain.pddl and problem.pddl for each rewriting in
``VARIANTS``.  Each keeps the task (the same states, operators and optimal cost)
and changes only how it is written, as another author or a generator might:

* ``renamed``: objects, constants, predicates, actions and types renamed;
* ``shuffled``: declarations, objects, init facts, actions, action parameters
  and the conjuncts of every ``and`` in another order;
* ``untyped``: no types; each type becomes a unary predicate, required of the
  parameters and true of the objects (and their supertypes');
* ``one_type``: every type replaced by ``object`` (sound only for domains
  whose preconditions already tell the kinds apart, as the oc domain: checked
  by equal optimal costs and task sizes);
* ``tables_are_blocks``: the table parts declared with the blocks' type (the
  stacking domains; tables are never picked, so the task does not change);
* ``constants``: the problem's objects declared as domain constants;
* ``all``: renamed + shuffled + untyped together.

This module reads and writes PDDL with its own small s-expression code (nested
lists of lower-case strings), so it shares no code with ocplan's parser.
"""
from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path

# ----------------------------------------------------------------------------- s-expressions

Tree = list  # nested lists of str


def read(text: str) -> Tree:
    """The one top-level list of a PDDL file (comments dropped, lower case)."""
    tokens = []
    for line in text.splitlines():
        line = line.split(";", 1)[0]
        tokens += line.replace("(", " ( ").replace(")", " ) ").lower().split()
    stack: list[list] = [[]]
    for tok in tokens:
        if tok == "(":
            stack.append([])
        elif tok == ")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    (top,) = stack[0]
    return top


def write(tree, indent: int = 0) -> str:
    """The tree as PDDL text, one section or action part per line."""
    if isinstance(tree, str):
        return tree
    flat = "(" + " ".join(write(t) for t in tree) + ")"
    if len(flat) <= 100 or indent > 4:
        return flat
    pad = "  " * (indent + 1)
    return "(" + write(tree[0]) + "".join("\n" + pad + write(t, indent + 1) for t in tree[1:]) + ")"


def sections(tree: Tree) -> list:
    """The sections of ``(define (domain|problem N) SECTION ...)``."""
    return [t for t in tree[2:] if isinstance(t, list)]


def section(tree: Tree, key: str) -> list | None:
    for s in sections(tree):
        if s and s[0] == key:
            return s
    return None


def typed_list(items: list) -> list[tuple[object, object]]:
    """``a b - t c`` -> [(a, t), (b, t), (c, 'object')]."""
    out, pending = [], []
    i = 0
    while i < len(items):
        if items[i] == "-":
            out += [(name, items[i + 1]) for name in pending]
            pending = []
            i += 2
        else:
            pending.append(items[i])
            i += 1
    return out + [(name, "object") for name in pending]


def untyped_list(pairs) -> list:
    """[(a, t), (b, t), (c, 'object')] -> ``a b - t c`` (``- object`` only where needed)."""
    out: list = []
    pairs = list(pairs)
    for i, (name, typ) in enumerate(pairs):
        out.append(name)
        last = i + 1 == len(pairs)
        if last and typ == "object":
            break
        if last or pairs[i + 1][1] != typ:
            out += ["-", typ]
    return out


KEYWORDS = {"define", "domain", "problem", "and", "or", "not", "imply", "exists", "forall", "when", "either",
            "object", "=", "-", "increase", "decrease", "assign", "total-cost", "minimize", "maximize",
            "number"}  # (no durative actions: "at", "start" and "end" are names like any other)


def _symbols_in(tree, out: set) -> None:
    if isinstance(tree, str):
        if not tree.startswith(("?", ":")) and tree not in KEYWORDS and not _number(tree):
            out.add(tree)
    else:
        for t in tree:
            _symbols_in(t, out)


def _number(tok: str) -> bool:
    try:
        float(tok)
        return True
    except ValueError:
        return False


def _map(tree, f):
    if isinstance(tree, str):
        return f(tree)
    return [_map(t, f) for t in tree]


# ----------------------------------------------------------------------------- rewritings

def renamed(dom: Tree, prob: Tree, rng: random.Random) -> tuple[Tree, Tree]:
    """Every name (objects, constants, predicates, functions, actions, types,
    the domain and problem) replaced by a fresh one; variables too."""
    names: set = set()
    _symbols_in(dom, names)
    _symbols_in(prob, names)
    shuffled = sorted(names)
    rng.shuffle(shuffled)
    table = {name: f"n{i}-{name[::-1][:3].strip('-') or 'x'}" for i, name in enumerate(shuffled)}
    variables: dict[str, str] = {}

    def rename(tok: str) -> str:
        if tok.startswith("?"):
            return variables.setdefault(tok, f"?v{len(variables)}")
        return table.get(tok, tok)

    return _map(dom, rename), _map(prob, rename)


def _shuffle_and(tree, rng: random.Random):
    if isinstance(tree, str):
        return tree
    tree = [_shuffle_and(t, rng) for t in tree]
    if tree and tree[0] == "and":
        rest = tree[1:]
        rng.shuffle(rest)
        tree = ["and", *rest]
    return tree


def shuffled(dom: Tree, prob: Tree, rng: random.Random) -> tuple[Tree, Tree]:
    """Sections, declarations, objects, init facts, actions, parameters and
    conjuncts in a random order (the header and :requirements stay first)."""
    dom, prob = _shuffle_and(dom, rng), _shuffle_and(prob, rng)
    out_dom = dom[:2]
    head = [s for s in sections(dom) if s[0] in (":requirements",)]
    decls = [s for s in sections(dom) if s[0] in (":types", ":constants", ":predicates", ":functions")]
    bodies = [s for s in sections(dom) if s[0] not in (":requirements", ":types", ":constants", ":predicates",
                                                        ":functions")]
    for s in decls:
        if s[0] == ":predicates":
            rest = s[1:]
            rng.shuffle(rest)
            s[1:] = rest
        elif s[0] == ":constants":
            pairs = typed_list(s[1:])
            rng.shuffle(pairs)
            s[1:] = untyped_list(pairs)
    rng.shuffle(decls)
    # types must be declared before they are used: keep :types before :constants/:predicates
    decls.sort(key=lambda s: s[0] != ":types")
    for action in bodies:
        if action[0] == ":action":
            i = action.index(":parameters")
            pairs = typed_list(action[i + 1])
            rng.shuffle(pairs)
            action[i + 1] = untyped_list(pairs)
    rng.shuffle(bodies)
    out_dom += head + decls + bodies
    out_prob = prob[:2]
    for s in sections(prob):
        s = list(s)
        if s[0] == ":objects":
            pairs = typed_list(s[1:])
            rng.shuffle(pairs)
            s[1:] = untyped_list(pairs)
        elif s[0] == ":init":
            rest = s[1:]
            rng.shuffle(rest)
            s[1:] = rest
        out_prob.append(s)
    return out_dom, out_prob


def _supertypes(dom: Tree) -> dict[str, list[str]]:
    """type -> itself and its ancestors below ``object``."""
    types = section(dom, ":types")
    parent = {name: typ for name, typ in typed_list(types[1:])} if types else {}
    out = {}
    for t in parent:
        chain, seen = [], set()
        while t in parent and t != "object" and t not in seen:
            seen.add(t)
            chain.append(t)
            t = parent[t]
        out[chain[0]] = chain
    return out


def untyped(dom: Tree, prob: Tree, rng: random.Random | None = None) -> tuple[Tree, Tree]:
    """Types compiled away: ``(T ?x)`` preconditions and ``(T o)`` facts."""
    chains = _supertypes(dom)
    if not chains:
        return dom, prob
    tname = {t: f"is-{t}" for t in chains}

    def type_atoms(name, typ) -> list:
        if isinstance(typ, list):  # (either a b): a disjunction of the type predicates
            return [["or", *[[tname[t], name] for t in typ[1:] if t in tname]]]
        return [[tname[t], name] for t in chains.get(typ, [])]

    def strip_params(params: list) -> tuple[list, list]:
        pairs = typed_list(params)
        return [n for n, _ in pairs], [a for n, t in pairs for a in type_atoms(n, t)]

    def retype(tree):
        """Quantifiers: (forall (?x - t) F) -> (forall (?x) (imply (t ?x) F)), exists with and."""
        if isinstance(tree, str):
            return tree
        tree = [retype(t) for t in tree]
        if tree and tree[0] in ("forall", "exists") and len(tree) == 3 and isinstance(tree[1], list):
            names, atoms = strip_params(tree[1])
            if atoms:
                guard = atoms[0] if len(atoms) == 1 else ["and", *atoms]
                body = ["imply", guard, tree[2]] if tree[0] == "forall" else ["and", guard, tree[2]]
                return [tree[0], names, body]
        return tree

    new_dom = dom[:2]
    for s in sections(dom):
        s = list(s)
        if s[0] == ":requirements":
            s = [x for x in s if x != ":typing"]
        elif s[0] == ":types":
            continue
        elif s[0] == ":constants":
            s = [":constants", *[n for n, _ in typed_list(s[1:])]]
        elif s[0] == ":predicates":
            s = [":predicates", *[[p[0], *strip_params(p[1:])[0]] for p in s[1:]],
                 *[[tname[t], "?x"] for t in chains]]
        elif s[0] == ":functions":
            s = [":functions", *[[f[0], *strip_params(f[1:])[0]] if isinstance(f, list) else f
                                 for f in s[1:]]]
        elif s[0] in (":action", ":derived"):
            s = retype(s)
            if s[0] == ":derived":
                names, atoms = strip_params(s[1][1:])
                s[1] = [s[1][0], *names]
                s[2] = ["and", *atoms, s[2]] if atoms else s[2]
            else:
                i = s.index(":parameters")
                names, atoms = strip_params(s[i + 1])
                s[i + 1] = names
                if ":precondition" in s:
                    j = s.index(":precondition")
                    s[j + 1] = ["and", *atoms, s[j + 1]] if atoms else s[j + 1]
                elif atoms:
                    s += [":precondition", ["and", *atoms]]
        new_dom.append(s)
    constants = section(dom, ":constants")
    constant_facts = [a for n, t in typed_list(constants[1:]) for a in type_atoms(n, t)] if constants else []
    objects = section(prob, ":objects")
    object_facts = [a for n, t in typed_list(objects[1:]) for a in type_atoms(n, t)] if objects else []
    new_prob = prob[:2]
    for s in sections(prob):
        s = list(s)
        if s[0] == ":objects":
            s = [":objects", *[n for n, _ in typed_list(s[1:])]]
        elif s[0] == ":init":
            s = [*s, *constant_facts, *object_facts]
        elif s[0] == ":goal":
            s = [":goal", retype(s[1])]
        new_prob.append(s)
    return new_dom, new_prob


def one_type(dom: Tree, prob: Tree, rng: random.Random | None = None) -> tuple[Tree, Tree]:
    """Every type merged into ``object`` (no type declarations at all)."""
    def drop(items: list) -> list:
        return [n for n, _ in typed_list(items)]

    def strip(tree):
        if isinstance(tree, str):
            return tree
        tree = [strip(t) for t in tree]
        if tree and tree[0] in ("forall", "exists") and len(tree) == 3 and isinstance(tree[1], list):
            tree[1] = drop(tree[1])
        return tree

    new_dom = dom[:2]
    for s in sections(dom):
        s = list(s)
        if s[0] == ":types":
            continue
        if s[0] == ":requirements":
            s = [x for x in s if x != ":typing"]
        elif s[0] == ":constants":
            s = [":constants", *drop(s[1:])]
        elif s[0] in (":predicates", ":functions"):
            s = [s[0], *[[p[0], *drop(p[1:])] if isinstance(p, list) else p for p in s[1:]]]
        elif s[0] == ":action":
            s = strip(s)
            i = s.index(":parameters")
            s[i + 1] = drop(s[i + 1])
        elif s[0] == ":derived":
            s = strip(s)
            s[1] = [s[1][0], *drop(s[1][1:])]
        new_dom.append(s)
    new_prob = prob[:2]
    for s in sections(prob):
        s = list(s)
        if s[0] == ":objects":
            s = [":objects", *drop(s[1:])]
        elif s[0] == ":goal":
            s = [":goal", strip(s[1])]
        new_prob.append(s)
    return new_dom, new_prob


def tables_are_blocks(dom: Tree, prob: Tree, rng: random.Random | None = None,
                      merge: tuple[str, str] = ("table", "block")) -> tuple[Tree, Tree]:
    """Type ``table`` merged into ``block`` (the issue's example writing: the
    table parts declared with the blocks' type); unchanged without both types."""
    gone, kept = merge
    types = section(dom, ":types")
    declared = {n for n, _ in typed_list(types[1:])} if types else set()
    if not {gone, kept} <= declared:
        return dom, prob

    def retype(tree):
        if isinstance(tree, str):
            return kept if tree == gone else tree
        return [retype(t) for t in tree]

    new_dom = dom[:2]
    for s in sections(dom):
        if s[0] == ":types":
            s = [":types", *untyped_list([(n, t) for n, t in typed_list(s[1:]) if n != gone])]
        else:
            s = retype(s)
        new_dom.append(s)
    return new_dom, retype(prob)


def constants(dom: Tree, prob: Tree, rng: random.Random | None = None) -> tuple[Tree, Tree]:
    """The problem's objects moved to the domain's ``:constants``."""
    objects = section(prob, ":objects")
    if not objects or len(objects) == 1:
        return dom, prob
    new_dom = [x if not (isinstance(x, list) and x and x[0] == ":constants") else None for x in dom]
    new_dom = [x for x in new_dom if x is not None]
    old = section(dom, ":constants")
    merged = [":constants", *(old[1:] if old else []), *objects[1:]]
    # :constants goes after :types (or after :requirements)
    at = next((i + 1 for i, x in enumerate(new_dom) if isinstance(x, list) and x and x[0] == ":types"),
              next((i + 1 for i, x in enumerate(new_dom) if isinstance(x, list) and x and x[0] == ":requirements"), 2))
    new_dom.insert(at, merged)
    new_prob = [x for x in prob if not (isinstance(x, list) and x and x[0] == ":objects")]
    return new_dom, new_prob


def combined(dom: Tree, prob: Tree, rng: random.Random) -> tuple[Tree, Tree]:
    dom, prob = untyped(dom, prob, rng)
    dom, prob = shuffled(dom, prob, rng)
    return renamed(dom, prob, rng)


VARIANTS = {"renamed": renamed, "shuffled": shuffled, "untyped": untyped, "one_type": one_type,
            "tables_are_blocks": tables_are_blocks, "constants": constants, "all": combined}


def variant_texts(domain_text: str, problem_text: str, name: str, seed: int = 0) -> tuple[str, str]:
    """The domain and problem text of one rewriting."""
    dom, prob = read(domain_text), read(problem_text)
    dom, prob = VARIANTS[name](dom, prob, random.Random(seed))
    return write(dom) + "\n", write(prob) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("domain", type=Path)
    ap.add_argument("problem", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    for name in VARIANTS:
        d, p = variant_texts(args.domain.read_text(), args.problem.read_text(), name, args.seed)
        folder = args.out / name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "domain.pddl").write_text(d)
        (folder / "problem.pddl").write_text(p)
        print(folder)
    return 0


if __name__ == "__main__":
    sys.exit(main())
