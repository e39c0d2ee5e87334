"""Landmarks, their orderings, lmcount and the lama alternation
(ocplan.search.heuristics.landmarks, ocplan.search.lazy).

Landmarks and orderings are checked by brute force on the reachable state
spaces of small tasks (random ones and IPC problems)."""
from __future__ import annotations

import random

import pytest
from search_randomtasks import random_task
from search_reference import replay

from ocplan.api import instantiate
from ocplan.errors import InputError
from ocplan.pddl import parse_domain_file, parse_problem_file
from ocplan.search import Status, solve_task
from ocplan.search.heuristics.base import INF
from ocplan.search.budget import Budget
from ocplan.search.heuristics.landmarks import LandmarkCountHeuristic, LandmarkGraph
from ocplan.search.heuristics.relaxation import HFFHeuristic
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask, Operator, bits
from ocplan.validate.symbolic import validate_symbolic

SMALL_IPC = ["gripper/p01", "blocks/p01", "miconic/p01", "miconic/p02"]
SOLVE_IPC = ["gripper/p02", "blocks/p03", "logistics00/p02", "depot/p01", "driverlog/p02",
             "miconic/p03", "zenotravel/p02", "satellite/p02", "rovers/p02", "tpp/p03"]
SOLVE_ADL = ["miconic-simpleadl/p02", "miconic-fulladl/p01", "assembly/p01", "schedule/p01"]


def load(root, name):
    domain, problem = name.split("/")
    dom = parse_domain_file(root / domain / "domain.pddl")
    prob = parse_problem_file(root / domain / f"{problem}.pddl", dom)
    return dom, prob, instantiate(dom, prob)


def successors(task, s):
    return [(o, task.apply(s, o)) for o in range(len(task.operators)) if task.applicable(s, o)]


def avoiding(task, forbidden: int, limit: int = 200_000, lift=None):
    """States reachable from the initial state through states with none of
    the facts of ``forbidden`` (a mask; of the lifted states with ``lift``,
    ocplan.search.heuristics.negation), or None when the initial state has one."""
    lift = lift or (lambda s: s)
    if lift(task.init) & forbidden:
        return None
    seen = {task.init}
    stack = [task.init]
    while stack:
        s = stack.pop()
        for _, t in successors(task, s):
            if not lift(t) & forbidden and t not in seen:
                seen.add(t)
                stack.append(t)
        assert len(seen) < limit, "state space too large for the brute-force check"
    return seen


def check_graph(task, graph: LandmarkGraph):
    """Every landmark, natural and greedy-necessary ordering holds on every path
    (landmarks are facts of the graph's view: the task's, and the complements
    of negated facts)."""
    lift = graph.lift or (lambda s: s)
    view = graph.lifted_task
    for f in graph.landmarks:
        states = avoiding(task, 1 << f, lift=lift)
        if states is None:
            continue
        assert not any(task.is_goal(s) for s in states), f"fact {f} is no landmark"
        # and the relaxed task without f's achievers does not reach the goal
        reached = graph._reach_without(view.n_facts, bits(view.init), f)
        assert not all(reached[g] for g in view.goal)
    for q, p in graph.natural:
        # q true strictly before p: from states that never held q or p, no step reaches p.
        states = avoiding(task, (1 << q) | (1 << p), lift=lift)
        if states is None:
            continue
        for s in states:
            assert not any(lift(t) >> p & 1 for _, t in successors(task, s)), (q, p)
    for p, l in graph.greedy_necessary:
        # p true right before l first becomes true.
        states = avoiding(task, 1 << l, lift=lift)
        if states is None:
            continue
        for s in states:
            if any(lift(t) >> l & 1 for _, t in successors(task, s)):
                assert lift(s) >> p & 1, (p, l)


def solvable_random_tasks(n):
    out = []
    seed = 0
    while len(out) < n:
        task = random_task(seed, n_facts=9, n_ops=16)
        seed += 1
        r = solve_task(task, "bfs")
        if r.solved:
            out.append(task)
    return out


RANDOM = solvable_random_tasks(40)


@pytest.mark.parametrize("task", RANDOM, ids=lambda t: t.name)
def test_landmarks_and_orderings_of_random_tasks_hold_on_every_path(task):
    graph = LandmarkGraph(task)
    assert graph.complete
    assert set(task.goal) <= set(graph.landmarks)
    check_graph(task, graph)


def planted_disjunction_task(seed: int) -> GroundTask:
    """A random task whose goal fact's achievers each need one of a few
    ``q`` facts (other random operators move the ``q`` and ``p`` facts
    about): a disjunctive landmark, unless the search for landmarks finds a
    simple one in its place."""
    rng = random.Random(seed)
    n_p, n_q = 5, 4
    facts = tuple(("p", str(i)) for i in range(n_p)) + tuple(("q", str(i)) for i in range(n_q))
    q = list(range(n_p, n_p + n_q))
    goal_fact = 0
    ops = []
    for i, qf in enumerate(rng.sample(q, rng.randint(2, 3))):
        extra = rng.sample(range(1, n_p), rng.randint(0, 1))
        ops.append(Operator(f"finish{i}", (), tuple(sorted([qf] + extra)), (), (goal_fact,),
                            (), 1))
    for i in range(10):
        pre = sorted(rng.sample(range(1, n_p + n_q), rng.randint(0, 2)))
        add = sorted(rng.sample(range(1, n_p + n_q), rng.randint(1, 2)))
        dele = sorted(f for f in rng.sample(range(1, n_p + n_q), rng.randint(0, 2))
                      if f not in add)
        ops.append(Operator(f"move{i}", (), tuple(pre), (), tuple(add), tuple(dele), 1))
    init = (1 << rng.randrange(1, n_p)) | (1 << rng.choice(q))
    return GroundTask(facts=facts, operators=tuple(ops), init=init, goal=(goal_fact,),
                      name=f"planted{seed}")


def planted_with_disjunctions(n: int) -> list:
    out, seed = [], 0
    while len(out) < n:
        task = planted_disjunction_task(seed)
        seed += 1
        if solve_task(task, "bfs").solved and LandmarkGraph(task).disjunctive:
            out.append(task)
    return out


@pytest.mark.parametrize("task", planted_with_disjunctions(25), ids=lambda t: t.name)
def test_disjunctive_landmarks_of_random_tasks_hold_on_every_path(task):
    graph = LandmarkGraph(task)
    simple = graph.mask & ((1 << graph.view.n_facts) - 1)
    for i, d in graph.disjunctive.items():
        assert graph.mask >> i & 1 and i >= graph.view.n_facts
        assert 2 <= d.bit_count() <= 4
        assert not d & graph.view.init  # not true at once
        assert not d & simple  # no fact that is a landmark on its own
        assert len({graph.view.facts[f][0] for f in bits(d)}) == 1  # one predicate
        assert graph.parents[0] >> i & 1 or any(a == i for a, _ in graph.greedy_necessary)
    check_graph(task, graph)  # the disjunctions' bits by graph.lift


def test_disjunctive_landmark_makes_a_dropped_object_needed_again():
    """An object must end at one of two places (finish needs it at either):
    its holding is greedy-necessarily ordered before the disjunction, so
    picking it up and putting it down elsewhere gains nothing, where without
    disjunctive landmarks holding would count as done for good."""
    facts = (("at", "o", "l1"), ("at", "o", "l2"), ("at", "o", "l3"), ("holding", "o"),
             ("done", "o"))
    at1, at2, at3, holding, done = range(5)
    ops = [Operator("pick", (f"l{i + 1}",), (at,), (), (holding,), (at,), 1)
           for i, at in enumerate((at1, at2, at3))]
    ops += [Operator("drop", (f"l{i + 1}",), (holding,), (), (at,), (holding,), 1)
            for i, at in enumerate((at1, at2, at3))]
    ops += [Operator("finish", (f"l{i + 2}",), (at,), (), (done,), (), 1)
            for i, at in enumerate((at2, at3))]
    task = GroundTask(facts=facts, operators=tuple(ops), init=1 << at1, goal=(done,),
                      name="two-places")
    graph = LandmarkGraph(task)
    assert list(graph.disjunctive.values()) == [(1 << at2) | (1 << at3)]
    (d,) = graph.disjunctive
    assert (holding, d) in graph.greedy_necessary and (d, done) in graph.greedy_necessary
    h = LandmarkCountHeuristic(task, progression="future")
    h0, _ = h.root_function(task.init, 0)
    assert h0 == 3  # holding, the disjunction, done
    picked = task.apply(task.init, 0)
    assert h.transition_function(0, 0, picked, 1)[0] == 2
    back = task.apply(picked, 3)  # dropped where it was
    assert h.transition_function(1, 3, back, 2)[0] == 3  # holding needed again
    there = task.apply(picked, 4)  # dropped at l2
    assert h.transition_function(1, 4, there, 3)[0] == 1  # only done is left
    check_graph(task, graph)
    without = LandmarkGraph(task, disjunctive=False)
    assert not without.disjunctive
    assert without.mask == (1 << at1) | (1 << holding) | (1 << done)


@pytest.mark.parametrize("name", SMALL_IPC)
def test_landmarks_and_orderings_of_small_ipc_problems_hold(ipc_dir, name):
    task = load(ipc_dir, name)[2]
    graph = LandmarkGraph(task)
    assert graph.complete and graph.greedy_necessary
    assert len(graph.landmarks) > len(set(task.goal))  # more than the goals
    check_graph(task, graph)


def test_each_method_alone_is_sound_and_together_find_more(ipc_dir):
    task = load(ipc_dir, "miconic/p02")[2]
    hm1 = LandmarkGraph(task, use_backchaining=False)
    back = LandmarkGraph(task, use_hm1=False)
    both = LandmarkGraph(task)
    assert not hm1.greedy_necessary and not back.natural
    assert set(hm1.landmarks) | set(back.landmarks) <= set(both.landmarks)
    check_graph(task, hm1)
    check_graph(task, back)


def walk_states(task, heuristic, seed, steps=40):
    """A random walk from the initial state: (state, accepted, h) per step,
    with the heuristic told each transition."""
    rng = random.Random(seed)
    succ = SuccessorGenerator(task).function
    s = task.init
    h, _ = heuristic.root_function(s, 0)
    out = [(s, heuristic.accepted[0], h)]
    for sid in range(1, steps):
        ops = succ(s)
        if not ops:
            break
        o = rng.choice(ops)
        s = task.apply(s, o)
        h, pref = heuristic.transition_function(sid - 1, o, s, sid)
        for p in pref:
            assert task.applicable(s, p)
        out.append((s, heuristic.accepted[sid], h))
    return out


def follow_a_plan(task, heuristic):
    """The heuristic told each step of a lazy GBFS plan: (the last state, its
    state id, its h)."""
    plan = solve_task(task, "lazy_gbfs", "hff").plan
    ops = {(o.name, o.args): i for i, o in enumerate(task.operators)}
    s = task.init
    value, _ = heuristic.root_function(s, 0)
    for sid, step in enumerate(plan.steps, 1):
        o = ops[(step.action, step.args)]
        s = task.apply(s, o)
        value, _ = heuristic.transition_function(sid - 1, o, s, sid)
    return s, len(plan), value


@pytest.mark.parametrize("name", ["gripper/p01", "blocks/p02", "logistics00/p01"])
def test_lmcount_is_zero_exactly_on_goal_states_with_all_accepted(ipc_dir, name):
    task = load(ipc_dir, name)[2]
    h = LandmarkCountHeuristic(task, progression="accept")
    mask = h.graph.mask
    for seed in range(20):
        previous = 0
        for s, acc, value in walk_states(task, h, seed):
            assert acc & previous == previous and acc & ~mask == 0  # accepted only grows
            previous = acc
            assert value != INF
            assert (value == 0) == (task.is_goal(s) and acc == mask)
    # along a plan, the goal state has everything accepted and h = 0
    s, sid, value = follow_a_plan(task, h)
    assert task.is_goal(s) and h.accepted[sid] == mask and value == 0


def test_a_landmark_is_accepted_only_after_its_ordering_parents(ipc_dir):
    task = load(ipc_dir, "logistics00/p01")[2]
    h = LandmarkCountHeuristic(task, progression="accept")
    parents = h.graph.parents
    for seed in range(10):
        walk = walk_states(task, h, seed)
        for (_, before, _), (s, acc, _) in zip(walk, walk[1:]):
            for f in bits(acc & ~before):
                assert s >> f & 1 and parents[f] & ~before == 0


def validated(dom, prob, task, search, heuristic):
    r = solve_task(task, search, heuristic, time_limit=20)
    assert r.status is Status.SOLVED, (search, heuristic, r.status)
    assert replay(task, r.plan)
    v = validate_symbolic(dom, prob, r.plan.steps)
    assert v.valid, v.message
    return r


@pytest.mark.parametrize("name", SOLVE_IPC)
def test_lmcount_and_lama_plans_are_valid(ipc_dir, name):
    dom, prob, task = load(ipc_dir, name)
    validated(dom, prob, task, "lazy_gbfs", "lmcount")
    r = validated(dom, prob, task, "lama", None)
    assert r.stats.extra["heuristics"] == "hff,lmcount"
    assert r.stats.extra["landmarks"] >= len(set(task.goal))
    assert r.stats.extra["reasonable_orders"] == len(LandmarkGraph(task).reasonable)
    assert r.stats.evaluated >= r.stats.expanded > 0 and r.stats.extra["states"] > 0


@pytest.mark.parametrize("name", SOLVE_ADL)
def test_adl_tasks_run_on_the_relaxed_view(adl_dir, name):
    dom, prob, task = load(adl_dir, name)
    assert task.is_adl
    validated(dom, prob, task, "lazy_gbfs", "lmcount")
    validated(dom, prob, task, "lama", None)


def test_lama_options_and_names():
    task = RANDOM[0]
    for pref in (True, False):
        r = solve_task(task, "lama", preferred=pref)
        assert r.solved and r.config["search"] == "lama" and r.config["preferred"] is pref
    assert solve_task(task, "lama", "goalcount").stats.extra["heuristics"] == "goalcount,lmcount"
    assert solve_task(task, "lama", "lmcount").stats.extra["heuristics"] == "lmcount"
    # one-list searches get lmcount's path-free approximation
    assert solve_task(task, "gbfs", "lmcount").solved
    with pytest.raises(InputError, match="unknown heuristic"):
        solve_task(task, "lama", "lmcont")
    with pytest.raises(InputError, match="takes no weight"):
        solve_task(task, "lama", weight=2)


def test_unsolvable_and_trivial_tasks():
    from search_toytasks import relaxed_solvable_unsolvable_task, relaxed_unreachable_task

    for make in (relaxed_solvable_unsolvable_task, relaxed_unreachable_task):
        task = make()
        for search, h in (("lazy_gbfs", "lmcount"), ("lama", None)):
            assert solve_task(task, search, h).status is Status.UNSOLVABLE
    task = RANDOM[0]
    goal_init = task.replace(init=task.goal_mask)
    assert solve_task(goal_init, "lama").plan.steps == ()


# ---- reasonable orders, the "future" progression, novelty tie-breaking

def lifted_reachable(task, graph):
    from search_reference import reachable_states

    lift = graph.lift or (lambda s: s)
    return [lift(s) for s in reachable_states(task)]


def checked_mutexes(task):
    """The graph's proved mutexes (per fact a mask), after checking that no
    reachable state holds a pair."""
    from ocplan.search.heuristics.landmarks import interference_tables

    graph = LandmarkGraph(task)
    mutex = interference_tables(graph.view, graph.achievers)[2]
    view_facts = (1 << graph.view.n_facts) - 1  # without disjunctive landmarks' bits
    for s in lifted_reachable(task, graph):
        s &= view_facts
        for f in bits(s):
            assert not mutex[f] & s, (s, f)
    return mutex


@pytest.mark.parametrize("task", RANDOM[:20], ids=lambda t: t.name)
def test_proved_mutexes_hold_in_every_reachable_state(task):
    checked_mutexes(task)


@pytest.mark.parametrize("name", ["gripper/p01", "blocks/p01", "miconic/p01"])
def test_proved_mutexes_of_ipc_problems_hold(ipc_dir, name):
    mutex = checked_mutexes(load(ipc_dir, name)[2])
    # the robot in one room, the lift at one floor; in blocks every achiever of
    # a fact deletes its rivals only through a precondition: nothing proved
    assert any(mutex) == (name != "blocks/p01")


def order_task():
    """Goals a and b; achieving a deletes b: a should come first."""
    from ocplan.task.strips import GroundTask, Operator

    facts = (("a",), ("b",), ("c",))
    ops = (Operator("make-a", (), (), (), (0,), (1,), 1),
           Operator("make-b", (), (2,), (), (1,), (), 1),
           Operator("make-c", (), (), (), (2,), (), 1))
    return GroundTask(facts=facts, operators=ops, init=0, goal=(0, 1))


def test_reasonable_order_from_a_deleting_achiever():
    graph = LandmarkGraph(order_task())
    assert (0, 1) in graph.reasonable and (1, 0) not in graph.reasonable
    assert graph.reasonable_parents[1] == 1 << 0
    assert not LandmarkGraph(order_task(), reasonable=False).reasonable
    h = LandmarkCountHeuristic(order_task(), progression="future")
    # b achieved before a is future again: it must be achieved after a
    task = order_task()
    h.root_function(task.init, 0)
    s1 = task.apply(task.apply(task.init, 2), 1)  # c, then b
    h.transition_function(0, 2, task.apply(task.init, 2), 1)
    value, _ = h.transition_function(1, 1, s1, 2)
    past, future, _ = h.accepted[2]
    assert past >> 1 & 1 and future >> 1 & 1  # b reached, but needed again
    assert value == future.bit_count() == 2  # a, and b again


@pytest.mark.parametrize("name", ["logistics00/p01", "blocks/p02", "depot/p01", "gripper/p01"])
def test_reasonable_orders_of_ipc_problems_are_well_formed(ipc_dir, name):
    task = load(ipc_dir, name)[2]
    graph = LandmarkGraph(task)
    init = graph.view.init
    for a, b in graph.reasonable:
        assert a != b and graph.mask >> a & 1 and graph.mask >> b & 1
        assert not init >> a & 1  # else satisfied at once
        assert not graph.parents[a] >> b & 1  # not against a natural or gn order
    if name == "logistics00/p01":
        assert graph.reasonable  # load the truck before driving it away


@pytest.mark.parametrize("name", ["gripper/p01", "blocks/p02", "logistics00/p01"])
def test_future_progression_tracks_past_and_future_landmarks(ipc_dir, name):
    task = load(ipc_dir, name)[2]
    h = LandmarkCountHeuristic(task, progression="future")
    graph = h.graph
    lm = graph.mask
    holds = graph.lift or (lambda s: s)  # with the bits of disjunctive landmarks
    for seed in range(10):
        walk = walk_states(task, h, seed)
        previous_past = 0
        for (ps, (ppast, pfut, _), _), (s, (past, fut, _), value) in zip(walk, walk[1:]):
            ls, lps = holds(s), holds(ps)
            assert past == ppast | (ls & lm)  # past only grows, by what is true
            assert lm & ~past & ~fut == 0  # never reached: still future
            for f in bits(fut & ~pfut):  # future again only by a rule
                assert (task.goal_mask >> f & 1 and not ls >> f & 1) or \
                    (not ls >> f & 1 and graph.gn_children[f] & ~past) or \
                    graph.reasonable_parents[f] & ~past
            for f in bits(pfut & ~fut):  # done only when this step made it true
                assert ls >> f & 1 and not lps >> f & 1
            assert value == fut.bit_count() + (s & task.goal_neg_mask).bit_count()
            previous_past = past
        assert previous_past & ~lm == 0
    # along a plan every landmark is reached
    _, sid, _ = follow_a_plan(task, h)
    assert h.accepted[sid][0] == lm


@pytest.mark.parametrize("name", SOLVE_IPC[:6])
def test_lama_and_lazy_gbfs_with_and_without_novelty_landmark_preferences_and_acceptance(
        ipc_dir, name, monkeypatch):
    from ocplan.search import lazy, registry

    dom, prob, task = load(ipc_dir, name)
    for novelty in (True, False):
        monkeypatch.setattr(lazy, "NOVELTY", novelty)
        for pref in (True, False):
            monkeypatch.setattr(registry, "LANDMARK_PREFERRED", pref)
            validated(dom, prob, task, "lama", None)
        validated(dom, prob, task, "lazy_gbfs", "hff")
    r = lazy.lazy_alternation_search(
        task, [HFFHeuristic(task), LandmarkCountHeuristic(task, progression="accept")],
        Budget(20))
    assert r.status is Status.SOLVED and replay(task, r.plan)


def test_novelty_rank_prefers_states_with_a_new_fact_among_equal_h():
    from ocplan.search.lazy import novelty_rank

    seen: dict[int, int] = {}
    assert novelty_rank(seen, 3, 0b011) == 6  # new facts: novelty 1
    assert novelty_rank(seen, 3, 0b001) == 7  # nothing new at h 3
    assert novelty_rank(seen, 2, 0b001) == 4  # h 2 has its own record
    assert novelty_rank(seen, 3, 0b100) == 6


@pytest.mark.parametrize("task", RANDOM, ids=lambda t: t.name)
def test_searches_with_and_without_novelty_solve_every_solvable_random_task(task, monkeypatch):
    from ocplan.search import lazy

    for novelty in (True, False):
        monkeypatch.setattr(lazy, "NOVELTY", novelty)
        for search, h in (("lazy_gbfs", "hff"), ("lama", None)):
            r = solve_task(task, search, h)
            assert r.status is Status.SOLVED and replay(task, r.plan), (search, h, novelty)
