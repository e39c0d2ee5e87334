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
trivial and nothing more is done (networkx is not even imported).  Otherwise
the vertices of the singleton colours are dropped (after refinement, every
vertex of a colour sees a singleton neighbour the same way, so keeping them
fixed is automatic) and networkx's VF2 enumerates the colour- and
label-preserving automorphisms of what is left.  Groups above ``max_group``
elements are replaced by a subgroup built from the automorphisms found first.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

from ocplan.pddl.ast import Atom, Constant, Domain, Not, Problem, literals
from ocplan.task.strips import GroundTask

ObjectPerm = tuple[int, ...]   # position i -> index of the image of object i

DEFAULT_MAX_GROUP = 512
# VF2 recurses once per matched vertex; beyond this many vertices (left after
# dropping the singleton colours) detection is skipped rather than risked.
MAX_GRAPH_VERTICES = 20000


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
    compose: tuple[tuple[int, ...], ...] = field(repr=False, default=())  # [a][b] -> a o b
    inverse: tuple[int, ...] = field(repr=False, default=())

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
        members = [0]
        for k in range(1, self.size):
            if k in members:
                continue
            grown = _closure_ids(self.compose, members + [k], max_size)
            if grown is not None:
                members = grown
        pos = {k: i for i, k in enumerate(members)}
        elems = tuple(self.objects.elements[k] for k in members)
        objects = replace(self.objects, elements=elems, full_group=False)
        return TaskSymmetry(objects, tuple(self.fact_perm[k] for k in members),
                            tuple(self.op_perm[k] for k in members),
                            tuple(tuple(pos[self.compose[a][b]] for b in members) for a in members),
                            tuple(pos[self.inverse[k]] for k in members))

    def canonical(self, state: int) -> tuple[int, int]:
        """(the smallest image of ``state``, the element giving it)."""
        best, arg = state, 0
        for k in range(1, self.size):
            img = self.apply_to_state(k, state)
            if img < best:
                best, arg = img, k
        return best, arg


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


def _refine(colour_key: list, adj: list[list]) -> list[int]:
    """Stable colour refinement; colours are ints, deterministic (sorted keys)."""
    keys = sorted(set(colour_key), key=repr)
    rank = {k: i for i, k in enumerate(keys)}
    colour = [rank[k] for k in colour_key]
    n_colours = len(keys)
    while True:
        sig = [(colour[v], tuple(sorted((lab, colour[u]) for lab, u in adj[v])))
               for v in range(len(colour))]
        distinct = sorted(set(sig))
        if len(distinct) == n_colours:
            return colour
        rank2 = {s: i for i, s in enumerate(distinct)}
        colour = [rank2[s] for s in sig]
        n_colours = len(distinct)


def _compose(a: ObjectPerm, b: ObjectPerm) -> ObjectPerm:
    """a o b: first b, then a."""
    return tuple(a[j] for j in b)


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


def _closure_ids(compose, generators: list[int], cap: int) -> list[int] | None:
    """The element ids generated by ``generators`` under a composition table,
    sorted (identity 0 first); None when more than ``cap``."""
    group = {0}
    frontier = [0]
    while frontier:
        nxt = []
        for a in frontier:
            for gen in generators:
                p = compose[gen][a]
                if p not in group:
                    group.add(p)
                    if len(group) > cap:
                        return None
                    nxt.append(p)
        frontier = nxt
    return sorted(group)


def find_object_symmetries(domain: Domain, problem: Problem,
                           max_group: int = DEFAULT_MAX_GROUP) -> ObjectSymmetry:
    """The structural symmetry group of ``problem`` (at most ``max_group`` elements)."""
    start = time.perf_counter()
    objects, colour_key, adj = _colour_graph(domain, problem)
    n = len(objects)
    identity = tuple(range(n))
    colour = _refine(colour_key, adj)
    count: dict[int, int] = {}
    for c in colour:
        count[c] = count.get(c, 0) + 1

    def result(elements, full, note):
        return ObjectSymmetry(objects, tuple(elements), full, time.perf_counter() - start, note)

    if all(count[colour[v]] == 1 for v in range(n)):
        return result([identity], True, "colour refinement separates every object")
    keep = [v for v in range(len(colour)) if count[colour[v]] > 1]
    if len(keep) > MAX_GRAPH_VERTICES:
        return result([identity], False, f"graph too large ({len(keep)} vertices)")

    import networkx as nx
    from networkx.algorithms.isomorphism import GraphMatcher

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
        perm = list(identity)
        for v, w in iso.items():
            if v < n:
                perm[v] = w
        found.append(tuple(perm))
        if len(found) > max_group:
            break
    if len(found) <= max_group:
        return result(sorted(found), True, f"{len(found)} automorphisms")
    # Too many: keep the largest subgroup we can grow from the first ones found.
    group = {identity}
    generators: list[ObjectPerm] = []
    for p in found:
        if p in group:
            continue
        bigger = _closure(generators + [p], identity, max_group)
        if bigger is not None:
            generators.append(p)
            group = bigger
    return result(sorted(group), False,
                  f"more than {max_group} automorphisms; subgroup of {len(group)}")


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
    return replace(problem, init=tuple(atoms))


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
    position = {p: k for k, p in enumerate(elements)}
    compose = tuple(tuple(position[_compose(a, b)] for b in elements) for a in elements)
    inverse = tuple(row.index(0) for row in compose)
    return TaskSymmetry(symmetry, tuple(fact_perm), tuple(op_perm), compose, inverse)


def symmetric_instantiate(domain: Domain, problem: Problem,
                          max_group: int = DEFAULT_MAX_GROUP) -> GroundTask:
    """Instantiate ``problem`` closed under its structural symmetries.

    The returned task has the real initial state; its ``symmetry`` attribute is a
    ``TaskSymmetry`` (None when the group is trivial) and ``symmetry_info`` a
    dict for statistics."""
    from ocplan.task.instantiate import instantiate

    t0 = time.perf_counter()
    group = find_object_symmetries(domain, problem, max_group)
    info = {"symmetry_group": group.size, "symmetry_full_group": group.full_group,
            "symmetry_detect_s": round(group.seconds, 6), "symmetry_note": group.note}
    task = instantiate(domain, problem)
    ground = None
    if group.size > 1:
        ground = ground_symmetry(task, group)
        info["symmetry_reinstantiated"] = ground is None
        if ground is None:  # reachability from the real init misses some images
            closed = instantiate(domain, close_problem(problem, group))
            task = instantiate_init(closed, problem)
            ground = ground_symmetry(task, group)
        if ground is None:  # cannot happen for a closed task; stay correct anyway
            info["symmetry_note"] += "; images missing from the task, symmetry unused"
            info["symmetry_group"] = 1
    info["symmetry_total_s"] = round(time.perf_counter() - t0, 6)
    object.__setattr__(task, "symmetry", ground)
    object.__setattr__(task, "symmetry_info", info)
    return task


def instantiate_init(closed: GroundTask, problem: Problem) -> GroundTask:
    """``closed`` with its initial state set to ``problem``'s (every real initial
    fluent atom is a fact of the closed task)."""
    fact_id = {atom: i for i, atom in enumerate(closed.facts)}
    init = 0
    for a in problem.init:
        i = fact_id.get((a.predicate, *(t.name for t in a.args)))
        if i is not None:
            init |= 1 << i
    task = replace(closed, init=init)
    object.__setattr__(task, "stats", closed.stats)
    return task
