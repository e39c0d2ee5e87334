"""A* open-list order: lower f first; among equal f the lower h (higher g);
among equal f and h the newer state.  Observed through the states the search
expands (a successor generator that records its calls)."""
from ocplan.search.astar import astar_search
from ocplan.search.budget import Budget
from ocplan.search.heuristics.base import Heuristic
from ocplan.search.result import Status
from ocplan.search.successors import SuccessorGenerator
from ocplan.task.strips import GroundTask

from search_toytasks import op

S, A, B, C, GOAL = range(5)


class TableHeuristic(Heuristic):
    """h from a table of single-fact states (admissible on the task below)."""

    name = "table"
    admissible = True

    def __init__(self, task: GroundTask, values: dict[int, int]) -> None:
        super().__init__(task)
        self.function = lambda state: values[state.bit_length() - 1]


class RecordingSuccessors:
    def __init__(self, task: GroundTask) -> None:
        inner = SuccessorGenerator(task).function
        self.expanded: list[int] = []

        def function(state: int) -> list[int]:
            self.expanded.append(state.bit_length() - 1)
            return inner(state)

        self.function = function


def fork_task() -> GroundTask:
    """From S: to A (cost 1), B (cost 2) or C (cost 2); each reaches GOAL with
    total cost 3.  One fact per state."""
    return GroundTask(
        facts=(("s",), ("a",), ("b",), ("c",), ("goal",)),
        operators=(op("to-a", pre=(S,), add=(A,), delete=(S,), cost=1),
                   op("to-b", pre=(S,), add=(B,), delete=(S,), cost=2),
                   op("to-c", pre=(S,), add=(C,), delete=(S,), cost=2),
                   op("a-goal", pre=(A,), add=(GOAL,), delete=(A,), cost=2),
                   op("b-goal", pre=(B,), add=(GOAL,), delete=(B,), cost=1),
                   op("c-goal", pre=(C,), add=(GOAL,), delete=(C,), cost=1)),
        init=1 << S, goal=(GOAL,), unit_cost=False)


def run(values: dict[int, int]) -> tuple[list[int], list[str]]:
    task = fork_task()
    succ = RecordingSuccessors(task)
    result = astar_search(task, TableHeuristic(task, values), Budget(10), successors=succ)
    assert result.status is Status.SOLVED_OPTIMALLY and result.plan.cost == 3
    return succ.expanded, [step.action for step in result.plan.steps]


def test_equal_f_prefers_lower_h():
    # f(A) = 1 + 2 = f(B) = 2 + 1 = f(C) = 3: B and C (h 1) before A (h 2),
    # although A is generated first; the goal (f 3, h 0) ends the search.
    expanded, plan = run({S: 3, A: 2, B: 1, C: 1, GOAL: 0})
    assert A not in expanded
    assert expanded[0] == S and len(expanded) == 2


def test_equal_f_and_h_prefers_the_newer_state():
    # B and C tie on f and h; C is generated after B, so it goes first.
    expanded, plan = run({S: 3, A: 2, B: 1, C: 1, GOAL: 0})
    assert expanded == [S, C]
    assert plan == ["to-c", "c-goal"]


def test_lower_f_still_comes_first():
    # h(A) = 1 gives f(A) = 2 < 3: A is expanded first, whatever its h.
    expanded, plan = run({S: 2, A: 1, B: 1, C: 1, GOAL: 0})
    assert expanded[:2] == [S, A]
