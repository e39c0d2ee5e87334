"""ADL formulas on the ground level: expansion and auxiliary derived facts.

What ``ocplan.task.normalize`` leaves as *complex* parts of a condition (a
``forall``, a disjunction too large to split) is grounded here for one
binding of its free variables:

* quantifiers expand over the objects of their types (``forall`` into a
  conjunction, ``exists`` into a disjunction; an empty type gives true and
  false);
* static atoms, equality and atoms that can never become true are
  evaluated, and the formula simplified;
* what is left is a conjunction of fact literals, which joins the
  operator's preconditions, except for its disjunctions: each becomes an
  auxiliary derived fact with one rule per disjunct (memoised, so operators
  with the same disjunction share the fact).

A formula in negation normal form has no negation above an ``or``, so the
auxiliary facts occur only positively: the delete relaxation sees them as
goals to reach, as it sees preconditions.
"""
from __future__ import annotations

from itertools import product

from ocplan.pddl.ast import And, Atom, Exists, ForAll, Not, Or
from ocplan.task.normalize import ground_term
from ocplan.task.strips import Axiom

TRUE = ("true",)
FALSE = ("false",)


class FormulaGrounder:
    """Grounds NNF formulas to literals on fact ids, making auxiliary facts.

    ``fact_id``: atom -> id for the atoms that can become true; ``static``:
    the true atoms of static predicates; ``statics``: the static predicates;
    ``objects_of(types)``: the sorted objects of a type list; ``stratum_of``:
    fact id -> stratum for derived facts (missing: a fluent, stratum 0)."""

    def __init__(self, fact_id: dict, static: set, statics: frozenset, objects_of,
                 stratum_of: dict, first_aux_id: int) -> None:
        self.fact_id, self.static, self.statics = fact_id, static, statics
        self.objects_of, self.stratum_of = objects_of, stratum_of
        self.next_id = first_aux_id
        self.aux_facts: list[tuple] = []     # GroundAtom of each auxiliary fact
        self.axioms: list[Axiom] = []
        self._memo: dict[tuple, int] = {}

    # --- grounding -------------------------------------------------------------

    def ground(self, cond, binding: dict) -> tuple:
        """``cond`` (NNF) under ``binding`` (name -> object) as a ground formula:
        TRUE, FALSE, ("pos", f), ("neg", f), ("and", parts) or ("or", parts)."""
        if isinstance(cond, Atom):
            return self._atom(cond, binding, False)
        if isinstance(cond, Not):
            return self._atom(cond.atom, binding, True)
        if isinstance(cond, (And, Or)):
            return self._junction("and" if isinstance(cond, And) else "or",
                                  [self.ground(p, binding) for p in cond.parts])
        assert isinstance(cond, (ForAll, Exists)), cond
        names = [p.name for p in cond.params]
        domains = [self.objects_of(p.types) for p in cond.params]
        parts = []
        for values in product(*domains):
            inner = dict(binding)
            inner.update(zip(names, values))
            parts.append(self.ground(cond.body, inner))
        return self._junction("and" if isinstance(cond, ForAll) else "or", parts)

    def _atom(self, atom: Atom, binding: dict, negated: bool) -> tuple:
        args = tuple(ground_term(t, binding) for t in atom.args)
        if atom.predicate == "=":
            return FALSE if (args[0] == args[1]) == negated else TRUE
        key = (atom.predicate, *args)
        if atom.predicate in self.statics:
            return FALSE if (key in self.static) == negated else TRUE
        f = self.fact_id.get(key)
        if f is None:  # never true
            return TRUE if negated else FALSE
        return ("neg", f) if negated else ("pos", f)

    @staticmethod
    def _junction(kind: str, parts: list) -> tuple:
        unit, zero = (TRUE, FALSE) if kind == "and" else (FALSE, TRUE)
        flat: dict = {}
        for p in parts:
            if p == zero:
                return zero
            if p == unit:
                continue
            if p[0] == kind:
                flat.update(dict.fromkeys(p[1]))
            else:
                flat[p] = None
        if not flat:
            return unit
        if len(flat) == 1:
            return next(iter(flat))
        return (kind, tuple(flat))

    # --- compiling to literals -----------------------------------------------

    def literals(self, gf: tuple) -> tuple[set, set] | None:
        """(positive, negative) fact ids whose conjunction is ``gf``, with an
        auxiliary fact for each disjunction; None when ``gf`` is false."""
        if gf == FALSE:
            return None
        pos: set = set()
        neg: set = set()
        for part in (gf[1] if gf[0] == "and" else (gf,)):
            kind = part[0]
            if kind == "pos":
                pos.add(part[1])
            elif kind == "neg":
                neg.add(part[1])
            elif kind == "or":
                pos.add(self._aux(part))
        if pos & neg:
            return None
        return pos, neg

    def _aux(self, disjunction: tuple) -> int:
        head = self._memo.get(disjunction)
        if head is not None:
            return head
        rules = []
        for disjunct in disjunction[1]:
            lits = self.literals(disjunct)
            if lits is not None:
                rules.append(lits)
        head = self.next_id
        self.next_id += 1
        self._memo[disjunction] = head
        self.aux_facts.append((f"ocplan:or-{len(self.aux_facts)}",))
        stratum = 0
        for pos, neg in rules:
            for f in pos:
                stratum = max(stratum, self.stratum_of.get(f, 0))
            for f in neg:
                if f in self.stratum_of:
                    stratum = max(stratum, self.stratum_of[f] + 1)
        self.stratum_of[head] = stratum
        for pos, neg in rules:
            self.axioms.append(Axiom(head, tuple(sorted(pos)), tuple(sorted(neg)), stratum))
        return head

    def conjunction(self, parts, binding: dict) -> tuple[set, set] | None:
        """The literals of the conjunction of the NNF formulas ``parts``."""
        gf = self._junction("and", [self.ground(p, binding) for p in parts])
        return self.literals(gf)
