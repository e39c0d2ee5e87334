"""Fact landmarks with orderings, and LAMA's landmark-count heuristic.

A *fact landmark* is a fact true at some point of every plan.  Landmarks are
found on the delete relaxation (for ADL tasks its ``relaxed_view``: one
operator per conditional effect, one per axiom; negative conditions dropped),
where every real plan is a relaxed plan, so they are landmarks of the task:

* **h^m=1 labels** (Zhu and Givan 2003, as in Keyder et al.): the greatest
  fix point of ``L(p) = {p} u  /\\_{achievers o of p} \\/_{q in pre(o)} L(q)``
  (``L(p) = {p}`` for facts of the initial state), computed with fact
  bitmasks; every fact of ``L(g)`` for a goal ``g`` is a landmark, and
  ``q in L(p)`` is a *natural* ordering (q is true strictly before p first is).
* **Backchaining** (Richter, Helmert and Westphal 2008): for a landmark
  ``l`` not true initially, the relaxed exploration from the initial state
  without the achievers of ``l`` gives its *first achievers* (achievers
  applicable before ``l`` is ever true); a precondition shared by all of them
  holds in the state right before ``l`` first becomes true: a landmark,
  *greedy-necessarily* ordered before ``l``.  So is a *disjunctive landmark*,
  a set of 2-4 facts of one predicate such that every first achiever needs
  one of them (tidybot: the object at one of its goal places, which orders
  holding it before; without it lmcount counts an object picked up and put
  down anywhere as progress).  New landmarks are backchained from in turn.
* **Reasonable orders** ``a ->r b`` (Hoffmann, Porteous and Sebastia 2004,
  approximated as in LAMA; ``LandmarkGraph._reasonable_orders``): achieving
  a would destroy b, which is needed later, so a should come first.  They
  are advice, not facts about every plan.

Each landmark is proved when found, so a time cap on the backchaining keeps
what was found; the h^m=1 labels are sound only at their fix point, so when
they hit their cap they are dropped whole.

Landmarks are fact ids, so the landmark sets (accepted, parents, children) are
fact bitmasks like states: ``acc & state``, ``mask.bit_count()``.  A
disjunctive landmark gets the id after the view's facts (``n + i``), and the
graph's ``lift`` sets its bit in a state where one of its facts holds.

The heuristic (``LandmarkCountHeuristic``, "lmcount") is path-dependent, as
LAMA's.  By default (progression "future", as Fast Downward's since 2023)
each search node keeps the landmarks *past* on its path and those *future*
(not yet achieved, or required again: false goals, false with a
greedy-necessary child not past, or with a reasonable parent not past); h =
the future landmarks plus the true negative goals.  Progression "accept" is
the older rule: per node the *accepted* landmarks, the parent's plus the
landmarks true in the node whose ordering parents are all accepted at the
parent (the initial state accepts its true landmarks); h = landmarks not
accepted + accepted ones required again, plus the true negative goals.  The
lazy search (``ocplan.search.lazy``) passes it each parent -> child
transition (``transition_function``); searches that only give a state get
``function``, a path-free approximation (accepted = the initial state's
landmarks and those true in the state).
"""
from __future__ import annotations

import time

from ocplan.search.heuristics.base import INF, Heuristic, relaxed_view
from ocplan.search.heuristics.negation import lifted, negation_view
from ocplan.task.strips import GroundTask, bits

#: Seconds the landmark generation may take before it stops (keeping what is
#: proved); the search then runs with fewer landmarks.
GENERATION_SECONDS = 10.0
#: lmcount's progression when none is named ("future" or "accept", see
#: LandmarkCountHeuristic): with "future" the lama search's first plans on the
#: sat set need 5 % fewer expansions (bench/results/first-plan-switches.md).
DEFAULT_PROGRESSION = "future"
#: The largest disjunctive landmark kept (facts), as Fast Downward's 4; below
#: 2 none are made.
DISJUNCTIVE_MAX_SIZE = 4
_UNREACHED = 1 << 30  # the layer of a fact the relaxed exploration never reaches


class LandmarkGraph:
    """Fact landmarks and orderings of a task (see the module).

    ``landmarks``: ascending landmark ids (the view's fact ids, then those
    of ``disjunctive``: id -> the mask of its facts); ``mask``: their
    bitmask; ``lift``: task state -> the graph's state (view facts and the
    disjunctive landmarks' bits), or None when that is the task state.  Per
    id, ``parents[f]`` is the mask of landmarks ordered before ``f`` (natural
    and greedy-necessary), ``gn_children[f]`` the mask of landmarks ``f`` is
    greedy-necessarily ordered before.  ``natural`` and ``greedy_necessary``
    list the orderings as (before, after) pairs.  ``achievers[f]`` are the
    view's operators adding ``f`` (one of its facts, for a disjunction)."""

    def __init__(self, task: GroundTask, seconds: float = GENERATION_SECONDS,
                 use_hm1: bool = True, use_backchaining: bool = True,
                 negation: bool = True, reasonable: bool = True,
                 disjunctive: bool = True) -> None:
        start = time.perf_counter()
        deadline = start + seconds
        self.lift = None
        if negation:  # negative conditions as complement facts (heuristics.negation)
            task, self.lift = negation_view(task)
        self.lifted_task = task
        view, owner = relaxed_view(task)
        self.view, self.owner = view, owner
        n = view.n_facts
        ops = view.operators
        pre = [tuple(sorted(set(o.pre))) for o in ops]
        adds = [tuple(sorted(set(o.add))) for o in ops]
        pre_of: list[list[int]] = [[] for _ in range(n)]
        achievers: list[list[int]] = [[] for _ in range(n)]
        for o in range(len(ops)):
            for f in pre[o]:
                pre_of[f].append(o)
            for f in adds[o]:
                achievers[f].append(o)
        self._pre, self._adds, self._pre_of = pre, adds, pre_of
        self._pre_count = [len(p) for p in pre]
        self._no_pre = [o for o, p in enumerate(pre) if not p]
        self.achievers = achievers
        init = view.init
        init_facts = bits(init)
        goals = sorted(set(view.goal))
        parents = [0] * n
        gn_children = [0] * n
        lm = 0
        for g in goals:
            lm |= 1 << g
        natural: set[tuple[int, int]] = set()
        gn: set[tuple[int, int]] = set()
        self.complete = True
        if use_hm1:
            labels = self._hm1_labels(n, init_facts, deadline)
            if labels is None:
                self.complete = False
            else:
                for g in goals:
                    if labels[g] is not None:
                        lm |= labels[g]
                for p in bits(lm):
                    lp = labels[p]
                    if lp is None:
                        continue
                    before = lp & ~(1 << p)
                    parents[p] |= before
                    for q in bits(before):
                        natural.add((q, p))
        self.disjunctive: dict[int, int] = {}
        if use_backchaining:
            lm = self._backchain(n, init, init_facts, lm, parents, gn_children, gn,
                                 disjunctive and DISJUNCTIVE_MAX_SIZE >= 2, deadline)
        self.n_ids = len(parents)
        if self.disjunctive:
            self.lift = _with_disjunctions(self.lift, self.disjunctive)
        self.mask = lm
        self.landmarks = bits(lm)
        self.parents = parents
        self.gn_children = gn_children
        self.natural = sorted(natural)
        self.greedy_necessary = sorted(gn)
        self.reasonable = (self._reasonable_orders(view, lm, parents, gn, goals)
                           if reasonable else [])
        self.reasonable_parents = [0] * self.n_ids
        for a, b in self.reasonable:
            self.reasonable_parents[b] |= 1 << a
        self.seconds = time.perf_counter() - start

    def _backchain(self, n: int, init: int, init_facts: list[int], lm: int,
                   parents: list[int], gn_children: list[int], gn: set[tuple[int, int]],
                   with_disjunctions: bool, deadline: float) -> int:
        """Backchaining from every landmark not true initially (see the
        module); fills ``parents``, ``gn_children``, ``gn`` and
        ``self.disjunctive`` (their ids are appended to the tables and to
        ``self.achievers``) and returns the landmark mask."""
        pre, pre_mask, achievers = self._pre, self.view.pre_mask, self.achievers
        disjunctive = self.disjunctive
        predicate = self._predicates() if with_disjunctions else None
        by_facts: dict[int, int] = {}  # disjunction mask -> landmark id
        claimed = 0  # facts of some disjunctive landmark
        layer = self._layers(n, init_facts)
        top = [max([layer[q] for q in p], default=0) for p in pre]  # when each op first applies
        queue = [f for f in bits(lm) if not init >> f & 1]
        done = set()
        while queue:
            if time.perf_counter() > deadline:
                self.complete = False
                break
            l = queue.pop()
            if l in done:
                continue
            done.add(l)
            # No achiever of l applies before the layer just before l's first,
            # so every fact of an earlier layer, or of that one, is reached
            # without them: an achiever applicable there is a first achiever.
            # Only the later ones need the exploration without l's achievers.
            first_layer = min([layer[f] for f in bits(disjunctive[l])]) if l >= n else layer[l]
            unsure = [o for o in achievers[l] if first_layer <= top[o] < _UNREACHED]
            if unsure:
                reached = self._reach_without(n, init_facts, l, unsure)
                first = [o for o in achievers[l] if top[o] < first_layer
                         or (top[o] < _UNREACHED and all(reached[q] for q in pre[o]))]
            else:
                first = [o for o in achievers[l] if top[o] < first_layer]
            if not first:  # no first achiever: l is unreachable
                continue
            shared = -1
            for o in first:
                shared &= pre_mask[o]
            for p in bits(shared):
                gn.add((p, l))
                parents[l] |= 1 << p
                gn_children[p] |= 1 << l
                if not lm >> p & 1:
                    lm |= 1 << p
                    if not init >> p & 1:
                        queue.append(p)
            for d in (_disjunctions(first, pre, predicate) if predicate else ()):
                if d & (init | lm):  # true at once, or implied by a simple landmark
                    continue
                i = by_facts.get(d)
                if i is None:
                    if d & claimed:  # overlaps a disjunctive landmark already found
                        continue
                    i = by_facts[d] = len(parents)
                    disjunctive[i] = d
                    claimed |= d
                    achievers.append(sorted({o for f in bits(d) for o in achievers[f]}))
                    parents.append(0)
                    gn_children.append(0)
                    lm |= 1 << i
                    queue.append(i)
                gn.add((i, l))
                parents[l] |= 1 << i
                gn_children[i] |= 1 << l
        # A disjunction holding a fact later found to be a landmark on its own
        # says less than that fact: it goes, with its orderings.
        dropped = 0
        for i, d in list(disjunctive.items()):
            if d & lm:
                dropped |= 1 << i
                del disjunctive[i]
        if dropped:
            lm &= ~dropped
            gn.difference_update({(a, b) for a, b in gn if dropped >> a & 1 or dropped >> b & 1})
            for f in range(len(parents)):
                parents[f] &= ~dropped
                gn_children[f] &= ~dropped
        return lm

    def _predicates(self) -> list:
        """Per fact of the view the name of its predicate, the class its
        disjunctive landmarks are drawn from (None for complements of negated
        facts, as Fast Downward leaves out negated atoms)."""
        return [None if f[0] == "not" else f[0] for f in self.view.facts]

    def _reasonable_orders(self, view: GroundTask, lm: int, parents: list[int],
                           gn: set[tuple[int, int]], goals: list[int]) -> list[tuple[int, int]]:
        """Reasonable orders ``a ->r b`` (Hoffmann, Porteous and Sebastia 2004),
        approximated as in LAMA: b must hold at some later point together with
        something a is needed for, and achieving a *interferes* with b, so a
        should come first (else b is destroyed and achieved again).

        Candidates: for a goal landmark b, every other landmark; for another
        b, the ordering parents (and their ancestors) of the landmarks b is
        greedy-necessarily ordered before.  a interferes with b when every
        achiever of a deletes b, or when something every achiever of a adds,
        or a greedy-necessary parent of a, is mutex with b.  Mutex pairs are
        proved by induction: not both true initially, and each one's
        achievers all delete the other without adding it.  Orders against an
        existing natural or greedy-necessary one, and from a landmark true
        initially (satisfied at once), are left out."""
        n = view.n_facts
        init = view.init
        killers, shared_adds, mutex = interference_tables(view, self.achievers)
        gn_parents = [0] * len(parents)
        for a, b in gn:
            gn_parents[b] |= 1 << a
        ancestors: dict[int, int] = {}

        def ancestors_of(f: int) -> int:
            """Landmarks ordered (transitively) before f."""
            known = ancestors.get(f)
            if known is not None:
                return known
            out, todo = 0, parents[f]
            while todo:
                out |= todo
                nxt = 0
                for p in bits(todo):
                    nxt |= parents[p]
                todo = nxt & ~out
            ancestors[f] = out
            return out

        goal_mask = 0
        for g in goals:
            goal_mask |= 1 << g
        lm &= (1 << n) - 1  # disjunctive landmarks take no reasonable orders
        orders = []
        for b in bits(lm):
            bb = 1 << b
            if goal_mask & bb:
                cands = lm & ~bb
            else:
                cands = 0
                for c in bits(self.gn_children[b]):
                    for p in bits(parents[c] & ~bb):
                        cands |= (1 << p) | ancestors_of(p)
                cands &= lm & ~bb
            cands &= ~init
            if not cands:
                continue
            mutex_b = mutex[b]
            for a in bits(cands):
                if parents[a] & bb:  # b is ordered before a already
                    continue
                if killers[b] >> a & 1 or shared_adds[a] & mutex_b or gn_parents[a] & mutex_b:
                    orders.append((a, b))
        return orders

    def _hm1_labels(self, n: int, init_facts: list[int], deadline: float):
        """Per fact its h^m=1 label (a fact mask; None: unreachable), or None
        when the deadline passes before the fix point."""
        pre, adds, pre_of = self._pre, self._adds, self._pre_of
        labels: list[int | None] = [None] * n
        for f in init_facts:
            labels[f] = 1 << f
        missing = [len(p) for p in pre]
        queue: list[int] = []  # operators to (re)evaluate
        queued = bytearray(len(pre))
        for o, c in enumerate(missing):
            if c == 0:
                queue.append(o)
                queued[o] = 1
        for f in init_facts:
            for o in pre_of[f]:
                missing[o] -= 1
                if missing[o] == 0 and not queued[o]:
                    queue.append(o)
                    queued[o] = 1
        # Rounds in breadth-first order (each round the operators queued by the
        # one before): labels then shrink along the relaxed layers, as hmax
        # grows, and few operators are evaluated again; depth-first order
        # re-evaluates many times as often.
        steps = 0
        while queue:
            current, queue = queue, []
            push = queue.append
            for o in current:
                steps += 1
                if not steps & 1023 and time.perf_counter() > deadline:
                    return None
                queued[o] = 0
                lo = 0
                for q in pre[o]:
                    lo |= labels[q]
                for f in adds[o]:
                    old = labels[f]
                    new = lo | (1 << f)
                    if old is not None:
                        new &= old
                        if new == old:
                            continue
                    labels[f] = new
                    for o2 in pre_of[f]:
                        if old is None:
                            missing[o2] -= 1
                            if missing[o2]:
                                continue
                        elif missing[o2]:
                            continue
                        if not queued[o2]:
                            push(o2)
                            queued[o2] = 1
        return labels

    def _layers(self, n: int, init_facts: list[int]) -> list[int]:
        """Per fact the layer of the relaxed exploration from the initial
        state where it is first reached (``_UNREACHED``: never)."""
        pre_of, adds = self._pre_of, self._adds
        layer = [_UNREACHED] * n
        for f in init_facts:
            layer[f] = 0
        missing = self._pre_count[:]
        fired = list(self._no_pre)
        frontier = list(init_facts)
        k = 0
        while frontier or fired:
            for f in frontier:  # facts of layer k: the operators they complete fire now
                for o in pre_of[f]:
                    missing[o] -= 1
                    if not missing[o]:
                        fired.append(o)
            frontier = []
            for o in fired:
                for a in adds[o]:
                    if layer[a] == _UNREACHED:
                        layer[a] = k + 1
                        frontier.append(a)
            fired = []
            k += 1
        return layer

    def _reach_without(self, n: int, init_facts: list[int], fact: int,
                       asked: list[int] | None = None) -> bytearray:
        """Facts reached by the relaxed exploration from the initial state
        without the operators that add ``fact`` (a 0/1 byte per fact), as far
        as the preconditions of the operators ``asked`` about (default: those
        banned ones) are concerned: the exploration stops once all of them are
        reached, the only facts the caller reads."""
        pre, adds, pre_of = self._pre, self._adds, self._pre_of
        banned = self.achievers[fact]
        wanted = bytearray(n)
        for o in (banned if asked is None else asked):
            for q in pre[o]:
                wanted[q] = 1
        reached = bytearray(n)
        stack = []
        for f in init_facts:
            reached[f] = 1
            stack.append(f)
        left = sum(wanted) - sum(1 for f in init_facts if wanted[f])
        if not left:
            return reached
        missing = self._pre_count[:]
        for o in banned:
            missing[o] = -1  # never reaches 0: a banned operator never fires
        for o in self._no_pre:
            if missing[o] == 0:
                for f in adds[o]:
                    if not reached[f]:
                        reached[f] = 1
                        stack.append(f)
                        if wanted[f]:
                            left -= 1
                            if not left:
                                return reached
        pop, push = stack.pop, stack.append
        while stack:
            for o in pre_of[pop()]:
                c = missing[o] - 1
                missing[o] = c
                if not c:
                    for f in adds[o]:
                        if not reached[f]:
                            reached[f] = 1
                            push(f)
                            if wanted[f]:
                                left -= 1
                                if not left:
                                    return reached
        return reached


def _disjunctions(first: list[int], pre, predicate) -> list[int]:
    """Disjunctive landmarks before a landmark whose first achievers are
    ``first`` (Richter, Helmert and Westphal 2008): per predicate, the
    preconditions of that predicate when every first achiever has one, so one
    of them holds right before the landmark first does.  Only sets of 2 to
    ``DISJUNCTIVE_MAX_SIZE`` facts (fact masks)."""
    masks: dict = {}
    counts: dict = {}
    for o in first:
        here = set()
        for q in pre[o]:
            key = predicate[q]
            if key is not None:
                masks[key] = masks.get(key, 0) | 1 << q
                here.add(key)
        for key in here:
            counts[key] = counts.get(key, 0) + 1
    return [m for key, m in masks.items()
            if counts[key] == len(first) and 2 <= m.bit_count() <= DISJUNCTIVE_MAX_SIZE]


def _with_disjunctions(lift, disjunctive: dict[int, int]):
    """``lift`` (task state -> view state, or None) followed by setting the
    bit of every disjunctive landmark one of whose facts holds."""
    pairs = tuple((1 << i, d) for i, d in disjunctive.items())

    def extend(state, pairs=pairs):
        for bit, d in pairs:
            if state & d:
                state |= bit
        return state

    if lift is None:
        return extend

    def lift_and_extend(state, lift=lift, extend=extend):
        return extend(lift(state))

    return lift_and_extend


def interference_tables(view: GroundTask, achievers: list[list[int]]):
    """Per fact f, as fact masks: ``killers[f]``, the facts whose every
    achiever deletes f (without adding it); ``shared_adds[f]``, the other
    facts every achiever of f adds; ``mutex[f]``, the facts proved never true
    together with f: not both true initially, and each one's achievers all
    delete the other (by induction, no step makes both true).  A fact without
    achievers deletes nothing."""
    n = view.n_facts
    adds, dels = view.add_mask, view.del_mask
    kills = [0] * n
    shared_adds = [0] * n
    for f in range(n):
        if achievers[f]:
            k = a = -1
            for o in achievers[f]:
                k &= dels[o] & ~adds[o]
                a &= adds[o]
            kills[f], shared_adds[f] = k, a & ~(1 << f)
    killers = [0] * n
    for f in range(n):
        for b in bits(kills[f]):
            killers[b] |= 1 << f
    init = view.init
    mutex = [killers[f] & kills[f] & (~init if init >> f & 1 else -1) for f in range(n)]
    return killers, shared_adds, mutex


def landmark_graph(task: GroundTask) -> LandmarkGraph:
    """The task's landmark graph, built once per task (cached on it)."""
    graph = task.__dict__.get("_landmark_graph")
    if graph is None:
        graph = task.__dict__["_landmark_graph"] = LandmarkGraph(task)
    return graph


class LandmarkCountHeuristic(Heuristic):
    """LAMA's landmark count (see the module); preferred operators: the
    applicable operators achieving a *leaf* landmark (not accepted, false,
    all ordering parents accepted).

    ``transition_function(parent_id, op, state, state_id) -> (h, preferred)``
    evaluates a state reached from the search node ``parent_id`` (its
    accepted set stored by an earlier call) and stores the node's accepted
    set under ``state_id``; ``root_function(state, state_id)`` starts a
    search.  ``accepted[state_id]`` holds the sets (fact masks)."""

    name = "lmcount"
    preferred_operators = True
    path_dependent = True

    PROGRESSIONS = ("accept", "future")

    def __init__(self, task: GroundTask, graph: LandmarkGraph | None = None,
                 progression: str | None = None, preferred: bool = True) -> None:
        super().__init__(task)
        progression = progression or DEFAULT_PROGRESSION
        if progression not in self.PROGRESSIONS:
            raise ValueError(f"unknown landmark progression {progression!r}")
        self.progression = progression
        preferred_ops = preferred  # the name ``preferred`` is the function below
        graph = graph or landmark_graph(task)
        self.graph = graph
        lm = graph.mask
        parents = graph.parents
        gn_children = graph.gn_children
        lift = graph.lift
        if lift is not None:  # states are lifted to the graph's view; goals are its
            task = graph.lifted_task
        gm, gneg = task.goal_mask, task.goal_neg_mask
        gn_parent_mask = 0
        for f in graph.landmarks:
            if gn_children[f]:
                gn_parent_mask |= 1 << f
        # False goals without any achiever: a true dead end.
        no_achiever = 0
        for f in task.goal:
            if not graph.achievers[f]:
                no_achiever |= 1 << f
        # Achievers in the task's operator ids (ADL: the owners of effect
        # operators; axioms achieve nothing a search applies).
        owner = graph.owner
        task_achievers: list[tuple[int, ...]] = [()] * graph.n_ids
        for f in graph.landmarks:
            achs = graph.achievers[f]
            if owner is not None:
                achs = [owner[o] for o in achs if owner[o] >= 0]
            task_achievers[f] = tuple(dict.fromkeys(achs))
        pre_mask, neg_mask = task.pre_mask, task.neg_mask
        accepted: dict[int, int] = {}
        self.accepted = accepted
        init_acc = task.init & lm

        def value(state, acc, gm=gm, gneg=gneg, lm=lm, gn_parent_mask=gn_parent_mask,
                  gn_children=gn_children, no_achiever=no_achiever):
            h = (lm & ~acc).bit_count()
            again = acc & ~state
            if again:
                false_goals = again & gm
                if false_goals:
                    if false_goals & no_achiever:
                        return INF
                    h += false_goals.bit_count()
                r = again & gn_parent_mask & ~gm
                while r:
                    low = r & -r
                    if gn_children[low.bit_length() - 1] & ~acc:
                        h += 1
                    r ^= low
            if gneg:
                h += (state & gneg).bit_count()
            return h

        def preferred(state, acc, lm=lm, parents=parents, task_achievers=task_achievers,
                      pre_mask=pre_mask, neg_mask=neg_mask):
            out = []
            r = lm & ~acc & ~state
            while r:
                low = r & -r
                r ^= low
                f = low.bit_length() - 1
                if parents[f] & ~acc:
                    continue
                for o in task_achievers[f]:
                    pm = pre_mask[o]
                    if (state & pm) == pm and not state & neg_mask[o]:
                        out.append(o)
            return list(dict.fromkeys(out)) if out else out

        def progress(acc, state, lm=lm, parents=parents):
            new = state & lm & ~acc
            if not new:
                return acc
            add = 0
            while new:
                low = new & -new
                new ^= low
                if not parents[low.bit_length() - 1] & ~acc:
                    add |= low
            return acc | add

        def transition(parent_id, op, state, state_id, accepted=accepted, value=value,
                       preferred=preferred, progress=progress):
            acc = progress(accepted[parent_id], state)
            accepted[state_id] = acc
            h = value(state, acc)
            if h == INF or not h:
                return h, []
            return h, preferred(state, acc)

        def root(state, state_id, accepted=accepted):
            accepted.clear()
            acc = state & lm  # the root accepts every landmark true in it
            accepted[state_id] = acc
            h = value(state, acc)
            return h, ([] if h == INF or not h else preferred(state, acc))

        def lmcount(state, init_acc=init_acc, lm=lm, value=value):
            return value(state, init_acc | (state & lm))

        def lmcount_preferred(state, init_acc=init_acc, lm=lm, value=value):
            acc = init_acc | (state & lm)
            h = value(state, acc)
            return h, ([] if h == INF or not h else preferred(state, acc))

        if not preferred_ops:  # as lama-first's landmark heuristic (pref=false)
            def preferred(state, acc):
                return []
        if progression == "future":
            transition, root = self._future_progression(task, graph, preferred, no_achiever,
                                                        gn_parent_mask)

        if lift is not None:
            def transition(parent_id, op, state, state_id, inner=transition, lift=lift):
                return inner(parent_id, op, lift(state), state_id)

            def root(state, state_id, inner=root, lift=lift):
                return inner(lift(state), state_id)

        self.value_function = value
        self.progress_function = progress
        self.transition_function = transition
        self.root_function = root
        self.function = lifted(lmcount, lift)
        self.preferred_function = lifted(lmcount_preferred, lift)

    def _future_progression(self, task: GroundTask, graph: LandmarkGraph, preferred,
                            no_achiever: int, tails: int):
        """``transition`` and ``root`` of the "future" progression, as in Fast
        Downward since 2023: per node the landmarks *past* (true at some point
        of its path) and *future* (still to be achieved, maybe again).  A
        landmark stops being future when a transition makes it true; it is
        future again when it is a false goal, false with a greedy-necessary
        child not past, or ordered after a reasonable parent not past.  h is
        the number of future landmarks, plus the true negative goals.
        ``accepted[state_id]`` holds ``(past, future, state)`` (the state: a
        landmark true in the parent already was not made true by the step)."""
        lm = graph.mask
        gm, gneg = task.goal_mask, task.goal_neg_mask
        gn_children = graph.gn_children
        rparents = graph.reasonable_parents
        heads = 0  # landmarks with reasonable parents (``tails``: with greedy-necessary children)
        for f in graph.landmarks:
            if rparents[f]:
                heads |= 1 << f
        goal_lms = gm & lm
        accepted = self.accepted

        def again(state, past, future, goal_lms=goal_lms, tails=tails, heads=heads,
                  gn_children=gn_children, rparents=rparents):
            """``future`` plus the landmarks required again."""
            future |= goal_lms & ~state
            r = tails & ~state & ~future
            while r:
                low = r & -r
                r ^= low
                if gn_children[low.bit_length() - 1] & ~past:
                    future |= low
            r = heads & ~future
            while r:
                low = r & -r
                r ^= low
                if rparents[low.bit_length() - 1] & ~past:
                    future |= low
            return future

        def value(state, past, future):
            if future & ~state & no_achiever:
                return INF, []
            h = future.bit_count() + (state & gneg).bit_count()
            if not h:
                return 0, []
            # preferred: achievers of future landmarks whose ordering parents are past
            return h, preferred(state, lm & ~(future & ~state))

        def transition(parent_id, op, state, state_id, accepted=accepted):
            ppast, pfuture, pstate = accepted[parent_id]
            past = ppast | (state & lm)
            future = pfuture & ~(state & ~pstate)
            future = again(state, past, future)
            accepted[state_id] = (past, future, state)
            return value(state, past, future)

        def root(state, state_id, accepted=accepted):
            accepted.clear()
            past = state & lm
            future = (lm & ~state) | (past & heads)
            future = again(state, past, future)
            accepted[state_id] = (past, future, state)
            return value(state, past, future)

        return transition, root
