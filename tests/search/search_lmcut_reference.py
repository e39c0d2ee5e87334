"""From-scratch references for LM-cut's incremental parts, for the tests:
``check_round`` is passed as ``LMCutHeuristic(task, check_round=check_round)``
and recomputes each round's hmax and cut the slow way."""
from __future__ import annotations

import math

INF = math.inf


def check_round(pre, adds, cost, facts, status, cut, dist, pcf) -> None:
    """Raises AssertionError when a round's delete-and-rederive cut, its
    incremental hmax values or its precondition choices differ from a fresh
    computation."""
    in_zone = [x == 1 for x in status]
    assert sorted(cut) == cut_from_scratch(pre, adds, in_zone, facts), \
        "delete-and-rederive cut differs from a fresh exploration"
    exact = hmax_from_scratch(pre, adds, cost, facts, len(dist))
    assert dist == exact, "incremental hmax differs from a fresh computation"
    assert all(dist[pcf[o]] == max([dist[q] for q in pre[o]])
               for o in range(len(pre)) if pcf[o] >= 0), "a choice is not a maximum"


def hmax_from_scratch(pre, adds, cost, facts, n_all: int) -> list[float]:
    """hmax by plain fixpoint iteration (slow)."""
    dist = [INF] * n_all
    for f in facts:
        dist[f] = 0
    changed = True
    while changed:
        changed = False
        for o, p in enumerate(pre):
            value = max([dist[q] for q in p]) + cost[o]
            for a in adds[o]:
                if value < dist[a]:
                    dist[a] = value
                    changed = True
    return dist


def cut_from_scratch(pre, adds, in_zone: list[bool], facts) -> list[int]:
    """Step 3 by a plain forward exploration: the sorted operators applicable outside the zone with an effect in it."""
    reached = set(facts)
    cut: set[int] = set()
    changed = True
    while changed:
        changed = False
        for o, p in enumerate(pre):
            if o in cut or not all(q in reached for q in p):
                continue
            if any(in_zone[a] for a in adds[o]):
                cut.add(o)
            elif not reached.issuperset(adds[o]):
                reached.update(adds[o])
                changed = True
    return sorted(cut)
