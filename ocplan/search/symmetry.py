"""Structural symmetry: object permutations that leave a planning task unchanged
except for its initial state, and their ground form for orbit search.

A permutation ``sigma`` of the objects is a *structural symmetry* when it keeps

* every object's declared types,
* the constants the action schemas name (``air`` and ``hand`` in the oc
  domain; constants the schemas never mention, such as the oc faces, may move),
* the static facts of the initial state (predicates no schema adds or deletes),
* the goal, as a set of literals.

Then ``sigma`` maps the ground operators onto ground operators with the same
cost, and a state ``s`` and ``sigma(s)`` have the same optimal goal distance,
so a search may keep one state per orbit (``ocplan.search.orbit``).  The
initial state need not be kept: orbit search starts from it anyway.

Finding the group: a coloured graph has one vertex per object (coloured by its
types; a schema constant gets its own colour), one per static fact and per goal
literal (coloured by predicate and kind), and an edge from a fact to each of
its arguments, labelled with the argument positions.  Colour refinement
(1-dimensional Weisfeiler-Leman) first splits the colours as far as counting
neighbours can; when every object ends up alone in its colour the group is
trivial and nothing more is done.  Otherwise an individualization-refinement
search (the scheme of nauty and bliss, without their pruning refinements)
finds generators, each verified on the facts; the group is their closure, cut
to a subgroup of at most ``max_group`` elements.  Enumerating every
automorphism with networkx's VF2 (``vf2_automorphisms``) gives the same group
and is the tests' reference; it was too slow as the detector (seconds on
visitall's grids and on groups of hundreds of elements).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

from ocplan.pddl.ast import Atom, Constant, Domain, Not, Problem, literals
from ocplan.task.strips import GroundTask

ObjectPerm = tuple[int, ...]   # position i -> index of the image of object i

DEFAULT_MAX_GROUP = 512
# Detection stops after this many refinements (deterministic) or this long
# (a safety net) and keeps the subgroup found so far: every generator is
# verified, so that is still sound.
MAX_REFINEMENTS = 2000
DETECTION_SECONDS = 2.0


@dataclass(frozen=True)
class ObjectSymmetry:
    """A group of object permutations (identity first), closed under composition."""

    objects: tuple[str, ...]              # all objects and constants, sorted by name
    elements: tuple[ObjectPerm, ...]      # the group; elements[0] is the identity
    full_group: bool                      # False when capped to a subgroup
    seconds: float
    note: str = ""                        # why the group is what it is

    @property
    def size(self) -> int:
        return len(self.elements)

    def mapping(self, k: int) -> dict[str, str]:
        """Element ``k`` as a name -> name dict (moved objects only)."""
        objs = self.objects
        return {objs[i]: objs[j] for i, j in enumerate(self.elements[k]) if i != j}


@dataclass(frozen=True)
class TaskSymmetry:
    """The group acting on one ground task's fact and operator ids."""

    objects: ObjectSymmetry
    fact_perm: tuple[tuple[int, ...], ...]   # [k][fact id] -> fact id
    op_perm: tuple[tuple[int, ...], ...]     # [k][operator id] -> operator id

    @property
    def size(self) -> int:
        return len(self.fact_perm)

    def apply_to_state(self, k: int, state: int) -> int:
        perm = self.fact_perm[k]
        out = 0
        s = state
        while s:
            low = s & -s
            out |= 1 << perm[low.bit_length() - 1]
            s ^= low
        return out

    def subgroup(self, max_size: int) -> "TaskSymmetry":
        """A subgroup of at most ``max_size`` elements (identity first), grown
        greedily from the elements in order."""
        elements = self.objects.elements
        identity = elements[0]
        group, kept = {identity}, []
        for p in elements[1:]:
            if p not in group:
                bigger = _closure(kept + [p], identity, max_size)
                if bigger is not None:
                    kept.append(p)
                    group = bigger
        members = [k for k, p in enumerate(elements) if p in group]  # sorted, identity first
        objects = replace(self.objects, elements=tuple(elements[k] for k in members),
                          full_group=False)
        return TaskSymmetry(objects, tuple(self.fact_perm[k] for k in members),
                            tuple(self.op_perm[k] for k in members))


# --------------------------------------------------------------------------- the object group

def _static_predicates(domain: Domain) -> tuple[frozenset, frozenset]:
    """(static predicates, predicates the schemas mention)."""
    changed = {a.predicate for s in domain.schemas for a in (*s.add, *s.delete)}
    mentioned = set(changed)
    for s in domain.schemas:
        for lit in literals(s.pre):
            mentioned.add((lit.atom if isinstance(lit, Not) else lit).predicate)
    mentioned.discard("=")
    return frozenset(mentioned - changed), frozenset(mentioned)


def _schema_constants(domain: Domain) -> set[str]:
    names: set[str] = set()
    for s in domain.schemas:
        atoms = [lit.atom if isinstance(lit, Not) else lit for lit in literals(s.pre)]
        for a in (*atoms, *s.add, *s.delete):
            names.update(t.name for t in a.args if isinstance(t, Constant))
    return names


def _object_types(domain: Domain, problem: Problem) -> dict[str, tuple[str, ...]]:
    declared: dict[str, set[str]] = {}
    for p in (*domain.constants, *problem.objects):
        declared.setdefault(p.name, set()).update(p.types)
    return {name: tuple(sorted(declared[name])) for name in sorted(declared)}


def _colour_graph(domain: Domain, problem: Problem):
    """(object names, initial vertex colours, adjacency lists of (label, vertex)).

    Vertices 0..n-1 are the objects; the others are facts and goal literals."""
    types = _object_types(domain, problem)
    objects = tuple(types)
    index = {name: i for i, name in enumerate(objects)}
    fixed = _schema_constants(domain)
    static, mentioned = _static_predicates(domain)
    # A static predicate the goal names decides whether the goal can hold: keep it.
    goal_preds = {(lit.atom if isinstance(lit, Not) else lit).predicate
                  for lit in literals(problem.goal)}
    changed = {a.predicate for s in domain.schemas for a in (*s.add, *s.delete)}
    static = static | (goal_preds - changed)
    mentioned = mentioned | goal_preds
    colour_key: list = [("object", types[o], o if o in fixed else "") for o in objects]
    adj: list[list] = [[] for _ in objects]

    def add_fact(key: tuple, args: tuple[str, ...]) -> None:
        v = len(colour_key)
        colour_key.append(key)
        positions: dict[int, list[int]] = {}
        for pos, name in enumerate(args):
            positions.setdefault(index[name], []).append(pos)
        edges = []
        for obj, pos in positions.items():
            label = tuple(pos)
            edges.append((label, obj))
            adj[obj].append((label, v))
        adj.append(edges)

    seen = set()
    for atom in problem.init:
        if atom.predicate in static and atom.predicate in mentioned:
            args = tuple(t.name for t in atom.args)
            if (atom.predicate, args) not in seen:
                seen.add((atom.predicate, args))
                add_fact(("static", atom.predicate), args)
    goal_seen = set()
    for lit in literals(problem.goal):
        negated = isinstance(lit, Not)
        atom: Atom = lit.atom if negated else lit
        args = tuple(t.name for t in atom.args)
        key = ("goal-not" if negated else "goal", atom.predicate)
        if (key, args) not in goal_seen:
            goal_seen.add((key, args))
            add_fact(key, args)
    return objects, colour_key, adj


def _initial_colours(colour_key: list) -> list[int]:
    keys = sorted(set(colour_key), key=repr)
    rank = {k: i for i, k in enumerate(keys)}
    return [rank[k] for k in colour_key]


def _refine(colour: list[int], adj: list[list]) -> list[int]:
    """Stable colour refinement of ``colour``.  New colours are the ranks of the
    sorted signatures, so the result depends on the colours only, never on
    vertex numbers: isomorphic inputs give matching outputs."""
    n_colours = len(set(colour))
    while True:
        sig = [(colour[v], tuple(sorted([(lab, colour[u]) for lab, u in adj[v]])))
               for v in range(len(colour))]
        distinct = sorted(set(sig))
        if len(distinct) == n_colours:
            return colour
        rank = {s: i for i, s in enumerate(distinct)}
        colour = [rank[s] for s in sig]
        n_colours = len(distinct)


class _Budget(Exception):
    pass


class _AutomorphismSearch:
    """Generators of the object automorphisms by individualization-refinement.

    The first path individualizes, cell by cell, the first object of the first
    non-singleton object cell until the objects are discrete (leaf 0).  Then,
    from the deepest level up, for each other object ``w`` of that level's cell
    that the generators found so far cannot map the chosen object to, the
    subtree with ``w`` individualized is searched for a leaf that matches
    leaf 0 colour by colour; a match that maps every static fact and goal
    literal onto one is a generator.  Each generator is verified, so a search
    cut short by its budget yields a subgroup, never a wrong permutation."""

    def __init__(self, colour0: list[int], adj: list[list], n_objects: int,
                 facts: list[tuple], max_refinements: int, deadline: float) -> None:
        self.adj = adj
        self.n = n_objects
        self.facts = facts
        self.fact_set = set(facts)
        self.refinements = 0
        self.max_refinements = max_refinements
        self.deadline = deadline
        self.base = _refine(colour0, adj)

    def individualize(self, colour: list[int], v: int) -> list[int]:
        self.refinements += 1
        if self.refinements > self.max_refinements or time.perf_counter() > self.deadline:
            raise _Budget
        new = list(colour)
        new[v] = max(colour) + 1  # a colour of its own
        return _refine(new, self.adj)

    def target_cell(self, colour: list[int]) -> list[int] | None:
        count: dict[int, int] = {}
        for c in colour[:self.n]:
            count[c] = count.get(c, 0) + 1
        cells = [c for c, k in count.items() if k > 1]
        if not cells:
            return None
        c = min(cells)
        return [v for v in range(self.n) if colour[v] == c]

    def is_automorphism(self, perm: list[int]) -> bool:
        fact_set = self.fact_set
        return all((key, tuple([perm[a] for a in args])) in fact_set for key, args in self.facts)

    def matching_leaf(self, colour: list[int], depth: int) -> list[int] | None:
        """A leaf below ``colour`` that maps leaf 0 to an automorphism, depth
        first.  A node whose colour histogram differs from the first path's at
        the same depth is no image of it: its subtree is skipped."""
        if sorted(colour) != self.shapes[depth]:
            return None
        cell = self.target_cell(colour)
        if cell is None:
            where = {colour[v]: v for v in range(self.n)}
            leaf0 = self.leaf0
            try:
                perm = [where[leaf0[v]] for v in range(self.n)]
            except KeyError:
                return None
            return perm if self.is_automorphism(perm) else None
        for x in cell:
            perm = self.matching_leaf(self.individualize(colour, x), depth + 1)
            if perm is not None:
                return perm
        return None

    def generators(self) -> tuple[list[ObjectPerm], bool]:
        """(generators, complete): complete is False when the budget ran out."""
        path = []
        colour = self.base
        try:
            while (cell := self.target_cell(colour)) is not None:
                path.append((colour, cell, cell[0]))
                colour = self.individualize(colour, cell[0])
        except _Budget:
            return [], False
        self.leaf0 = colour
        self.shapes = [sorted(c) for c, _, _ in path] + [sorted(colour)]
        gens: list[ObjectPerm] = []
        try:
            for depth in reversed(range(len(path))):
                colour, cell, v = path[depth]
                orbit = _orbit(v, gens)
                for w in cell:
                    if w in orbit:
                        continue
                    perm = self.matching_leaf(self.individualize(colour, w), depth + 1)
                    if perm is not None:
                        gens.append(tuple(perm))
                        orbit = _orbit(v, gens)
        except _Budget:
            return gens, False
        return gens, True


def _orbit(v: int, gens: list[ObjectPerm]) -> set[int]:
    orbit = {v}
    frontier = [v]
    while frontier:
        x = frontier.pop()
        for g in gens:
            y = g[x]
            if y not in orbit:
                orbit.add(y)
                frontier.append(y)
    return orbit


def _compose(a: ObjectPerm, b: ObjectPerm) -> ObjectPerm:
    """a o b: first b, then a."""
    return tuple(map(a.__getitem__, b))


def _closure(generators: list[ObjectPerm], identity: ObjectPerm, cap: int) -> set | None:
    """The group generated by ``generators``; None when it exceeds ``cap``."""
    group = {identity}
    frontier = [identity]
    while frontier:
        nxt = []
        for g in frontier:
            for h in generators:
                p = _compose(h, g)
                if p not in group:
                    group.add(p)
                    if len(group) > cap:
                        return None
                    nxt.append(p)
        frontier = nxt
    return group


def find_object_symmetries(domain: Domain, problem: Problem,
                           max_group: int = DEFAULT_MAX_GROUP,
                           time_budget: float = DETECTION_SECONDS) -> ObjectSymmetry:
    """The structural symmetry group of ``problem`` (at most ``max_group``
    elements; a subgroup when it is larger or the search runs out of time)."""
    start = time.perf_counter()
    objects, colour_key, adj = _colour_graph(domain, problem)
    n = len(objects)
    identity = tuple(range(n))

    def result(elements, full, note):
        return ObjectSymmetry(objects, tuple(sorted(elements)), full,
                              time.perf_counter() - start, note)

    colour0 = _initial_colours(colour_key)
    search = _AutomorphismSearch(colour0, adj, n, _fact_tuples(colour0, adj, n),
                                 MAX_REFINEMENTS, start + time_budget)
    if search.target_cell(search.base) is None:
        return result([identity], True, "colour refinement separates every object")
    gens, complete = search.generators()
    note = f"{len(gens)} generators" + ("" if complete else " (search budget ran out)")
    group = _closure(gens, identity, max_group)
    if group is not None:
        return result(group, complete, note)
    # Too large: the largest subgroup we can grow from the generators in order.
    group, kept = {identity}, []
    for p in gens:
        if p in group:
            continue
        bigger = _closure(kept + [p], identity, max_group)
        if bigger is not None:
            kept.append(p)
            group = bigger
    return result(group, False, note + f"; more than {max_group} elements, "
                                       f"subgroup of {len(group)}")


def _fact_tuples(colour0: list[int], adj: list[list], n: int) -> list[tuple]:
    """Each fact vertex as (initial colour, argument objects by position)."""
    out = []
    for v in range(n, len(adj)):
        args: dict[int, int] = {}
        for label, obj in adj[v]:
            for pos in label:
                args[pos] = obj
        out.append((colour0[v], tuple(args[i] for i in range(len(args)))))
    return out


def vf2_automorphisms(domain: Domain, problem: Problem, limit: int) -> list[ObjectPerm] | None:
    """Every object automorphism by networkx's VF2 on the refined graph (the
    reference the individualization-refinement search is tested against);
    None when there are more than ``limit``."""
    import networkx as nx
    from networkx.algorithms.isomorphism import GraphMatcher

    objects, colour_key, adj = _colour_graph(domain, problem)
    n = len(objects)
    colour = _refine(_initial_colours(colour_key), adj)
    count: dict[int, int] = {}
    for c in colour:
        count[c] = count.get(c, 0) + 1
    # After refinement every vertex of a colour sees a singleton neighbour the
    # same way, so singleton colours can be left out of the matching.
    keep = [v for v in range(len(colour)) if count[colour[v]] > 1]
    kept = set(keep)
    graph = nx.Graph()
    for v in keep:
        graph.add_node(v, c=colour[v])
    for v in keep:
        for label, u in adj[v]:
            if u in kept and v < u:
                graph.add_edge(v, u, p=label)
    matcher = GraphMatcher(graph, graph, node_match=lambda a, b: a["c"] == b["c"],
                           edge_match=lambda a, b: a["p"] == b["p"])
    found: list[ObjectPerm] = []
    for iso in matcher.isomorphisms_iter():
        perm = list(range(n))
        for v, w in iso.items():
            if v < n:
                perm[v] = w
        found.append(tuple(perm))
        if len(found) > limit:
            return None
    return sorted(found)


# --------------------------------------------------------------------------- the ground group

def close_problem(problem: Problem, symmetry: ObjectSymmetry) -> Problem:
    """``problem`` with the initial state replaced by the union of its images, so
    relaxed reachability finds every image of every reachable operator."""
    objs = symmetry.objects
    index = {name: i for i, name in enumerate(objs)}
    atoms = dict.fromkeys(problem.init)
    for perm in symmetry.elements[1:]:
        for a in problem.init:
            args = tuple(Constant(objs[perm[index[t.name]]]) for t in a.args)
            atoms.setdefault(Atom(a.predicate, args), None)
    return problem.replace(init=tuple(atoms))


def _generators(elements: tuple[ObjectPerm, ...]) -> list[tuple[int, int, int]]:
    """A breadth-first spanning tree of the group: (element, generator, element it
    extends) with element = generator o extended, so every element's permutation
    of thousands of ids is one composition away from a known one."""
    position = {p: k for k, p in enumerate(elements)}
    identity = elements[0]
    gens: list[int] = []
    group = {identity}
    for k, p in enumerate(elements):
        if p not in group:
            gens.append(k)
            group = _closure([elements[g] for g in gens], identity, len(elements)) or set()
    tree = []
    known = {0}
    frontier = [0]
    while frontier:
        nxt = []
        for k in frontier:
            for g in gens:
                m = position[_compose(elements[g], elements[k])]
                if m not in known:
                    known.add(m)
                    tree.append((m, g, k))
                    nxt.append(m)
        frontier = nxt
    return tree


def _maps_structure(task: GroundTask, fperm: tuple[int, ...], operm: tuple[int, ...]) -> bool:
    """True when the permutation maps every operator's conditions, effects and
    cost onto its image's, and the goal onto itself (the instantiator compiles
    by structure, so this holds unless something non-structural crept in)."""
    def image(ids: tuple[int, ...]) -> tuple[int, ...]:
        return tuple(sorted(map(fperm.__getitem__, ids)))

    ops = task.operators
    if image(task.goal) != task.goal or image(task.goal_neg) != task.goal_neg:
        return False
    for o, j in zip(ops, operm):
        p = ops[j]
        if (o.cost != p.cost or image(o.pre) != p.pre or image(o.add) != p.add
                or image(o.delete) != p.delete or image(o.pre_neg) != p.pre_neg):
            return False
    return True


def ground_symmetry(task: GroundTask, symmetry: ObjectSymmetry,
                    verify: bool = False) -> TaskSymmetry | None:
    """The group on ``task``'s ids; None when some image is missing from the task
    (the task is not closed under the group: see ``close_problem``) or, with
    ``verify``, when a generator does not map the operators' structure."""
    objs = symmetry.objects
    elements = symmetry.elements
    fact_id = {atom: i for i, atom in enumerate(task.facts)}
    op_id = {(o.name, o.args): i for i, o in enumerate(task.operators)}
    n_elems = len(elements)
    fact_perm: list = [None] * n_elems
    op_perm: list = [None] * n_elems
    fact_perm[0] = tuple(range(len(task.facts)))
    op_perm[0] = tuple(range(len(task.operators)))
    tree = _generators(elements)
    for k in {g for _, g, _ in tree}:  # the generators: look every image up by name
        rename = {name: objs[j] for name, j in zip(objs, elements[k])}
        get = rename.get
        try:
            fact_perm[k] = tuple(fact_id[(a[0], *map(get, a[1:], a[1:]))] for a in task.facts)
            op_perm[k] = tuple(op_id[(o.name, tuple(map(rename.__getitem__, o.args)))]
                               for o in task.operators)
        except KeyError:
            return None
        if verify and not _maps_structure(task, fact_perm[k], op_perm[k]):
            return None
        goal = tuple(sorted(map(fact_perm[k].__getitem__, task.goal)))
        if goal != task.goal:  # cheap sanity check, always on
            return None
    for m, g, k in tree:  # the others: compose (first k, then g)
        if fact_perm[m] is None:
            fact_perm[m] = tuple(map(fact_perm[g].__getitem__, fact_perm[k]))
            op_perm[m] = tuple(map(op_perm[g].__getitem__, op_perm[k]))
    return TaskSymmetry(symmetry, tuple(fact_perm), tuple(op_perm))


#: Closing a task under its group (re-instantiating from the images of the
#: initial state) is accepted when it adds at most this share of operators;
#: beyond, the search uses the subgroup under which the task as instantiated is
#: already closed (``stabiliser``).  A closure that multiplies the task makes
#: every heuristic call dearer and the blind search wider: a paper-16 task
#: written with tables and blocks of one type closed from 18,240 to 43,656
#: operators and then ran out of time where the plain task proves 16 in 7 s.
MAX_CLOSURE_GROWTH = 1.25


def stabiliser(task: GroundTask, symmetry: ObjectSymmetry,
               time_budget: float = DETECTION_SECONDS) -> ObjectSymmetry:
    """The subgroup of ``symmetry`` that maps ``task`` (as instantiated) onto
    itself: generated by the elements whose images of every fact and operator
    are in the task.  Those elements form a group, so the candidates are tried
    in order and each one outside the group found so far is checked in full (facts
    first, then operators) and added as a generator."""
    start = time.perf_counter()
    objs = symmetry.objects
    facts = set(task.facts)
    ops = {(o.name, o.args) for o in task.operators}
    identity = symmetry.elements[0]
    group, gens = {identity}, []
    for perm in symmetry.elements[1:]:
        if perm in group:
            continue
        if time.perf_counter() - start > time_budget:
            break
        rename = {name: objs[j] for name, j in zip(objs, perm)}
        get = rename.get
        if not all((a[0], *map(get, a[1:], a[1:])) in facts for a in task.facts):
            continue
        if not all((o.name, tuple(map(rename.__getitem__, o.args))) in ops for o in task.operators):
            continue
        gens.append(perm)
        group = _closure(gens, identity, len(symmetry.elements)) or group
    return ObjectSymmetry(objs, tuple(sorted(group)), False, symmetry.seconds + time.perf_counter() - start,
                          symmetry.note + f"; subgroup of {len(group)} that keeps the task as instantiated")


def symmetric_instantiate(domain: Domain, problem: Problem,
                          max_group: int = DEFAULT_MAX_GROUP,
                          plain: GroundTask | None = None) -> GroundTask:
    """Instantiate ``problem`` with its structural symmetries.

    The plain instantiation is kept, with the whole group, when it is already
    closed under it (the usual case).  Otherwise reachability runs again from
    the union of the images of the initial state (``close_problem``) and the
    real initial state is put back, but only when that adds at most
    ``MAX_CLOSURE_GROWTH`` operators; else the plain task is kept with the
    subgroup that maps it onto itself (``stabiliser``).  The returned task has
    the real initial state; its ``symmetry`` field is a ``TaskSymmetry`` (None
    when the group is trivial) and ``symmetry_info`` a dict for statistics
    (``GroundTask.with_symmetry``: sizes, what was done and its seconds).  Like
    ``ocplan.task.instantiate.instantiate`` it takes the domain as the caller
    wants costs read (api applies the metric rule); ``plain``: its task
    instantiated already (without symmetry), not instantiated again."""
    from ocplan.pddl.ast import is_conjunction
    from ocplan.task.instantiate import instantiate

    t0 = time.perf_counter()
    if not (domain.is_strips() and is_conjunction(problem.goal)):
        return (plain or instantiate(domain, problem)).with_symmetry(None, {
            "symmetry_group": 1, "symmetry_note": "not used: ADL task (STRIPS only)"})
    group = find_object_symmetries(domain, problem, max_group)
    info = {"symmetry_group": group.size, "symmetry_full_group": group.full_group,
            "symmetry_detect_s": round(group.seconds, 6), "symmetry_note": group.note}
    task = plain or instantiate(domain, problem)
    ground = None
    if group.size > 1:
        ground = ground_symmetry(task, group)
        info["symmetry_reinstantiated"] = False
        if ground is None:  # reachability from the real init misses some images
            t1 = time.perf_counter()
            closed = instantiate(domain, close_problem(problem, group))
            info["symmetry_closure_s"] = round(time.perf_counter() - t1, 6)
            info["symmetry_closure_operators"] = len(closed.operators)
            if len(closed.operators) <= MAX_CLOSURE_GROWTH * len(task.operators):
                task = instantiate_init(closed, problem)
                info["symmetry_reinstantiated"] = True
                ground = ground_symmetry(task, group)
            else:
                sub = stabiliser(task, group)
                info.update(symmetry_group=sub.size, symmetry_full_group=False, symmetry_note=sub.note,
                            symmetry_detect_s=round(sub.seconds, 6))
                ground = ground_symmetry(task, sub) if sub.size > 1 else None
        if ground is None and info["symmetry_group"] > 1:  # cannot happen; stay correct anyway
            info["symmetry_note"] += "; images missing from the task, symmetry unused"
            info["symmetry_group"] = 1
    info["symmetry_total_s"] = round(time.perf_counter() - t0, 6)
    return task.with_symmetry(ground, info)


def instantiate_init(closed: GroundTask, problem: Problem) -> GroundTask:
    """``closed`` with its initial state set to ``problem``'s (every real initial
    fluent atom is a fact of the closed task)."""
    fact_id = {atom: i for i, atom in enumerate(closed.facts)}
    init = 0
    for a in problem.init:
        i = fact_id.get((a.predicate, *(t.name for t in a.args)))
        if i is not None:
            init |= 1 << i
    return closed.replace(init=init)  # keeps closed.stats
