"""Unit tests of ocplan.task.instantiate on ASTs built in code."""
import pytest

from ocplan.task.instantiate import FALSE_GOAL, InstantiationStats, instantiate
from ocplan.task.strips import bits

from task_builders import domain, problem, schema, types
from task_check import optimal_plan, plan_is_valid


def op_names(task):
    return [str(o) for o in task.operators]


def atoms_of(task, ids):
    return {task.facts[i] for i in ids}


def find(task, text):
    for o in task.operators:
        if str(o) == text:
            return o
    raise AssertionError(f"no operator {text}")


BLOCKS = [
    schema("pickup", "?x - block", ["clear ?x", "ontable ?x", "handempty"], ["holding ?x"],
           ["clear ?x", "ontable ?x", "handempty"]),
    schema("putdown", "?x - block", ["holding ?x"], ["clear ?x", "ontable ?x", "handempty"],
           ["holding ?x"]),
    schema("stack", "?x ?y - block", ["holding ?x", "clear ?y", "not = ?x ?y"],
           ["on ?x ?y", "clear ?x", "handempty"], ["holding ?x", "clear ?y"]),
    schema("unstack", "?x ?y - block", ["on ?x ?y", "clear ?x", "handempty"],
           ["holding ?x", "clear ?y"], ["on ?x ?y", "clear ?x", "handempty"]),
]


def blocks_task(n=3, goal=("on b0 b1",)):
    bs = [f"b{i}" for i in range(n)]
    init = ["handempty"] + [f"clear {b}" for b in bs] + [f"ontable {b}" for b in bs]
    return domain(BLOCKS, typedefs=types("block")), problem(" ".join(bs) + " - block", init, list(goal))


def test_blocks_counts_and_ids_are_sorted_atoms():
    d, p = blocks_task(3)
    task = instantiate(d, p)
    # 3 pickup + 3 putdown + 6 stack (x != y) + 6 unstack
    assert len(task.operators) == 18
    assert list(task.facts) == sorted(task.facts)
    assert len(task.facts) == 1 + 3 + 3 + 3 + 6  # handempty, clear, ontable, holding, on
    assert op_names(task)[:3] == ["(pickup b0)", "(pickup b1)", "(pickup b2)"]
    assert "(stack b0 b0)" not in op_names(task)
    # schema order, then arguments
    names = [o.name for o in task.operators]
    assert names == sorted(names, key=["pickup", "putdown", "stack", "unstack"].index)
    assert isinstance(task.stats, InstantiationStats)
    assert task.stats.operators == 18 and task.stats.facts == task.n_facts
    assert task.stats.seconds >= 0


def test_only_reachable_operators():
    # d and e are never reached, so no move from them is produced, though
    # (road d e) holds.
    d = domain([schema("move", "?x ?y", ["at ?x", "road ?x ?y"], ["at ?y"], ["at ?x"])])
    p = problem("a b c d e", ["at a", "road a b", "road b c", "road d e"], ["at c"])
    task = instantiate(d, p)
    assert op_names(task) == ["(move a b)", "(move b c)"]
    assert ("at", "d") not in task.facts and ("at", "e") not in task.facts
    # static predicate 'road' is compiled away
    assert all(f[0] != "road" for f in task.facts)
    assert task.stats.static_atoms == 3


def test_false_static_precondition_means_no_operator():
    d = domain([schema("fly", "?x ?y", ["at ?x", "airport ?y"], ["at ?y"], ["at ?x"])])
    p = problem("a b c", ["at a", "airport b"], ["at b"])
    task = instantiate(d, p)
    # (fly b b) deletes and adds (at b): it stays true (deletes first), so the
    # operator changes nothing and is dropped
    assert op_names(task) == ["(fly a b)"]
    assert task.stats.reachable_operators == 2 and task.stats.no_effect_operators == 1
    o = find(task, "(fly a b)")
    assert atoms_of(task, o.pre) == {("at", "a")}
    assert atoms_of(task, o.add) == {("at", "b")} and atoms_of(task, o.delete) == {("at", "a")}


def test_add_and_delete_of_the_same_fact_keeps_it_true():
    d = domain([schema("touch", "?x", ["ready ?x"], ["mark ?x"], ["mark ?x", "ready ?x"])])
    p = problem("a", ["ready a", "mark a"], ["mark a"])
    task = instantiate(d, p)
    (o,) = task.operators
    assert atoms_of(task, o.add) == {("mark", "a")}
    assert atoms_of(task, o.delete) == {("ready", "a")}
    s = task.apply(task.init, 0)
    assert task.atoms(s) == [("mark", "a")]


def test_type_hierarchy_and_either_types():
    d = domain([
        schema("use", "?v - vehicle", ["ok"], ["used ?v"]),
        schema("load", "?x - either:truck,crate", ["ok"], ["loaded ?x"]),
    ], typedefs=types("vehicle", "truck - vehicle", "plane - vehicle", "crate", "thing"))
    p = problem("t1 - truck p1 - plane c1 - crate x - thing", ["ok"], ["used t1"])
    task = instantiate(d, p)
    assert op_names(task) == ["(use p1)", "(use t1)", "(load c1)", "(load t1)"]


def test_either_typed_object_belongs_to_both_types():
    d = domain([schema("a", "?x - t1", ["ok"], ["p ?x"]), schema("b", "?x - t2", ["ok"], ["q ?x"])],
               typedefs=types("t1", "t2"))
    p = problem("o - either:t1,t2 u - t2", ["ok"], ["p o"])
    assert op_names(instantiate(d, p)) == ["(a o)", "(b o)", "(b u)"]


def test_untyped_domain_and_domain_constants():
    d = domain([schema("go", "?x", ["at ?x", "not = ?x home"], ["at home"], ["at ?x"]),
                schema("rest", "", ["at home"], ["rested"])], constants="home")
    p = problem("a b", ["at a"], ["rested"])
    task = instantiate(d, p)
    assert op_names(task) == ["(go a)", "(rest)"]  # (at b) is never reached


def test_parameters_without_positive_precondition_range_over_their_type():
    d = domain([schema("paint", "?x - item ?c - colour", ["not painted ?x"], ["painted ?x"])],
               typedefs=types("item", "colour"))
    p = problem("i1 i2 - item red blue - colour", [], ["painted i1"])
    task = instantiate(d, p)
    assert op_names(task) == ["(paint i1 blue)", "(paint i1 red)", "(paint i2 blue)",
                              "(paint i2 red)"]
    o = find(task, "(paint i1 red)")
    assert atoms_of(task, o.pre_neg) == {("painted", "i1")}
    assert o.pre == ()


def test_equality_binds_and_filters():
    d = domain([schema("same", "?x ?y", ["p ?x", "= ?x ?y"], ["q ?y"]),
                schema("diff", "?x ?y", ["p ?x", "p ?y", "not = ?x ?y"], ["r ?x ?y"]),
                schema("never", "?x", ["p ?x", "not = ?x ?x"], ["s ?x"]),
                schema("consts", "?x", ["p ?x", "= a b"], ["s ?x"])])
    p = problem("a b c", ["p a", "p b"], ["q a"])
    task = instantiate(d, p)
    assert op_names(task) == ["(same a a)", "(same b b)", "(diff a b)", "(diff b a)"]


def test_repeated_variable_in_one_atom():
    d = domain([schema("loop", "?x ?y", ["edge ?x ?x", "edge ?x ?y"], ["seen ?y"])])
    p = problem("a b c", ["edge a a", "edge a b", "edge b c", "edge c c"], ["seen b"])
    assert op_names(instantiate(d, p)) == ["(loop a a)", "(loop a b)", "(loop c c)"]


def test_negative_preconditions():
    d = domain([
        # static negative: evaluated, operator only where (broken ?x) is false
        schema("fix", "?x", ["item ?x", "not broken ?x"], ["fixed ?x"]),
        # fluent negative that can become true: kept
        schema("open", "?x", ["item ?x", "not locked ?x"], ["opened ?x"], ["closed ?x"]),
        schema("lock", "?x", ["item ?x", "opened ?x"], ["locked ?x"]),
        # fluent negative on an atom never reached: always true, dropped
        schema("wave", "?x", ["item ?x", "not flying ?x"], ["waved ?x"]),
        schema("take-off", "?x", ["item ?x", "wings ?x"], ["flying ?x"]),
        # p and (not p) together: never applicable
        schema("absurd", "?x", ["fixed ?x", "not fixed ?x"], ["gone ?x"]),
    ])
    p = problem("a b", ["item a", "item b", "broken b", "wings a"], ["fixed a"])
    task = instantiate(d, p)
    names = op_names(task)
    assert "(fix a)" in names and "(fix b)" not in names
    assert atoms_of(task, find(task, "(open a)").pre_neg) == {("locked", "a")}
    assert find(task, "(wave b)").pre_neg == ()
    assert atoms_of(task, find(task, "(wave a)").pre_neg) == {("flying", "a")}
    assert not any(n.startswith("(absurd") for n in names)
    assert ("gone", "a") not in task.facts
    assert all(f[0] not in ("item", "broken", "wings") for f in task.facts)


def test_delete_only_predicates_stay_facts():
    d = domain([schema("eat", "?x", ["food ?x", "hungry"], ["full"], ["food ?x", "hungry"])])
    p = problem("a b", ["food a", "hungry"], ["full"])
    task = instantiate(d, p)
    assert op_names(task) == ["(eat a)"]
    assert ("food", "a") in task.facts and ("food", "b") not in task.facts


def test_goals_positive_negative_and_unreachable():
    d = domain([schema("on", "?x", ["switch ?x"], ["lit ?x"], ["dark ?x"])])
    p = problem("a b", ["switch a", "dark a", "dark b"], ["lit a", "not dark a", "lit b"])
    task = instantiate(d, p)
    assert [task.facts[i] for i in task.goal] == [("lit", "a"), ("lit", "b")]
    assert [task.facts[i] for i in task.goal_neg] == [("dark", "a")]
    # (lit b) is unreachable but kept, and nothing adds it
    lit_b = task.facts.index(("lit", "b"))
    assert not any(lit_b in o.add for o in task.operators)
    assert optimal_plan(task) is None


def test_negative_goal_on_unreachable_atom_is_dropped():
    d = domain([schema("on", "?x", ["switch ?x"], ["lit ?x"])])
    p = problem("a b", ["switch a"], ["lit a", "not lit b"])
    task = instantiate(d, p)
    assert task.goal_neg == ()


@pytest.mark.parametrize("goal, solvable", [
    (["road a b"], True), (["road b a"], False), (["not road a b"], False), (["not road b a"], True),
    (["= a a"], True), (["= a b"], False), (["not = a b"], True), (["not = a a"], False),
])
def test_static_goal_literals(goal, solvable):
    d = domain([schema("move", "?x ?y", ["at ?x", "road ?x ?y"], ["at ?y"], ["at ?x"])])
    p = problem("a b", ["at a", "road a b"], goal)
    task = instantiate(d, p)
    assert (FALSE_GOAL in task.facts) == (not solvable)
    assert (optimal_plan(task) is not None) == solvable


def test_action_costs():
    d = domain([schema("cheap", "?x", ["p ?x"], ["q ?x"], cost=2),
                schema("free", "?x", ["q ?x"], ["r ?x"], cost=0)], uses_costs=True)
    p = problem("a", ["p a"], ["r a"], metric="minimize (total-cost)")
    task = instantiate(d, p)
    assert [o.cost for o in task.operators] == [2, 0]
    assert task.unit_cost is False
    # without a metric, costs do not count
    p2 = problem("a", ["p a"], ["r a"])
    task2 = instantiate(d, p2)
    assert [o.cost for o in task2.operators] == [1, 1] and task2.unit_cost


def test_unit_cost_with_all_costs_one():
    d = domain([schema("a", "?x", ["p ?x"], ["q ?x"], cost=1)], uses_costs=True)
    task = instantiate(d, problem("a", ["p a"], ["q a"], metric="minimize (total-cost)"))
    assert task.unit_cost


def test_no_duplicate_operators_when_one_atom_matches_two_preconditions():
    d = domain([schema("pair", "?x ?y", ["p ?x", "p ?y"], ["q ?x ?y"])])
    task = instantiate(d, problem("a b", ["p a", "p b"], ["q a b"]))
    keys = [(o.name, o.args) for o in task.operators]
    assert len(keys) == len(set(keys)) == 4


def test_init_state_and_goal_masks():
    d, p = blocks_task(3, goal=("on b0 b1", "on b1 b2"))
    task = instantiate(d, p)
    assert sorted(task.facts[i] for i in bits(task.init)) == sorted(
        [("handempty",)] + [(k, f"b{i}") for k in ("clear", "ontable") for i in range(3)])
    cost, plan = optimal_plan(task)
    assert cost == 4
    steps = [(task.operators[i].name, task.operators[i].args) for i in plan]
    assert plan_is_valid(d, p, steps)


def test_undeclared_parameter_is_a_clear_error():
    from ocplan.errors import PDDLSemanticError
    d = domain([schema("bad", "?x", ["p ?y"], ["q ?x"])])
    with pytest.raises(PDDLSemanticError, match=r"undeclared parameter \?y"):
        instantiate(d, problem("a", [], ["q a"]))


def test_relevance_pruning_keeps_only_useful_operators():
    d = domain([schema("move", "?x ?y", ["at ?x", "road ?x ?y"], ["at ?y"], ["at ?x"]),
                schema("collect", "?x", ["at ?x", "coin ?x"], ["rich"], ["coin ?x"]),
                schema("paint", "?x", ["at ?x"], ["painted ?x"])])
    p = problem("a b c", ["at a", "road a b", "road b a", "road b c", "coin c"], ["rich"])
    full = instantiate(d, p)
    pruned = instantiate(d, p, prune_irrelevant=True)
    assert not any(o.name == "paint" for o in pruned.operators)
    assert len(pruned.operators) < len(full.operators)
    assert pruned.stats.reachable_operators == len(full.operators)
    assert pruned.stats.operators == len(pruned.operators)
    assert all(f[0] != "painted" for f in pruned.facts)
    assert optimal_plan(pruned)[0] == optimal_plan(full)[0] == 3


def test_schema_without_parameters_or_preconditions():
    d = domain([schema("start", "", [], ["on"]), schema("stop", "", ["on"], ["off"], ["on"])])
    task = instantiate(d, problem("", [], ["off"]))
    assert op_names(task) == ["(start)", "(stop)"]
    assert optimal_plan(task)[0] == 2


def test_empty_goal_is_satisfied_initially():
    d = domain([schema("start", "", [], ["on"])])
    task = instantiate(d, problem("a", [], []))
    assert task.goal == () and task.is_goal(task.init)


def test_objects_declared_twice_merge_their_types():
    d = domain([schema("a", "?x - t1", [], ["p ?x"]), schema("b", "?x - t2", [], ["q ?x"])],
               typedefs=types("t1", "t2"), constants="o - t1")
    p = problem("o - t2", [], ["p o"])
    assert op_names(instantiate(d, p)) == ["(a o)", "(b o)"]


def test_prune_irrelevant_keeps_negative_goals_reachable():
    # (not (lit a)) needs the operator that deletes (lit a), which needs (lit a)
    d = domain([schema("on", "?x", ["switch ?x"], ["lit ?x"]),
                schema("off", "?x", ["lit ?x"], ["dark ?x"], ["lit ?x"])])
    p = problem("a b", ["switch a", "switch b", "lit a"], ["not lit a"])
    task = instantiate(d, p, prune_irrelevant=True)
    assert op_names(task) == ["(on a)", "(off a)"]
    assert optimal_plan(task)[0] == 1


def test_stats_as_dict():
    d, p = blocks_task(3)
    stats = instantiate(d, p).stats.as_dict()
    assert set(stats) == {"facts", "operators", "reachable_operators", "mutex_operators",
                          "no_effect_operators", "static_atoms", "instantiate_s"}
    assert stats["operators"] == 18
