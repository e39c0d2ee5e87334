"""A synthetic task shaped like the paper's object-centered pick/place domain
(table "Universal POs for pick and place using object-centered predicates"):
two six-parameter schemas over the universal predicate ``oc``, used as an
instantiation stress test (about 21,000 reachable operators for four blocks).
Built as an AST, and printable as PDDL for whole-process timing."""
from __future__ import annotations

from task_builders import domain, problem, schema

SIDES = ("top", "bottom", "left", "right", "front", "back")
OPPOSITE = {"top": "bottom", "bottom": "top", "left": "right", "right": "left",
            "front": "back", "back": "front"}
TABLES = ("tablel", "tablem", "tabler")
PARAMS = "?obj-hand ?obj ?loc ?obj-loc ?loc-obj ?obj-force"

PICK_PRE = ["oc ?obj-hand ?obj air", "oc ?obj-loc ?obj ?loc", "oc ?loc-obj ?loc ?obj", "in hand air",
            "force ?obj ?obj-force", "oc ?obj-force ?obj air"]
PICK_ADD = ["oc ?obj-hand ?obj hand", "oc ?obj-loc ?obj air", "oc ?loc-obj ?loc air", "in hand ?obj"]
PICK_DEL = ["force ?obj ?obj-force", "oc ?obj-hand ?obj air", "oc ?obj-loc ?obj ?loc",
            "oc ?loc-obj ?loc ?obj", "in hand air"]
PLACE_PRE = ["oc ?obj-hand ?obj hand", "oc ?obj-loc ?obj air", "oc ?loc-obj ?loc air", "in hand ?obj",
             "force ?loc ?loc-obj", "isopposite ?obj-loc ?obj-force"]
PLACE_ADD = ["oc ?obj-hand ?obj air", "oc ?obj-loc ?obj ?loc", "oc ?loc-obj ?loc ?obj", "in hand air",
             "force ?obj ?obj-force"]
PLACE_DEL = ["oc ?obj-hand ?obj hand", "oc ?obj-loc ?obj air", "oc ?loc-obj ?loc air", "in hand ?obj"]


def blocks(n: int) -> list[str]:
    return [f"b{i}" for i in range(n)]


def init_atoms(n: int) -> list[str]:
    """Blocks 0..2 on the three tables, the rest stacked on block 0."""
    bs = blocks(n)
    atoms = ["in hand air"]
    atoms += [f"isopposite {s} {o}" for s, o in OPPOSITE.items()]
    for t in TABLES:
        atoms.append(f"force {t} top")
    below: dict[str, str] = {}
    for i, b in enumerate(bs):
        below[b] = TABLES[i] if i < len(TABLES) else bs[i - 1 if i > len(TABLES) else 0]
    for b in bs:
        atoms.append(f"oc bottom {b} {below[b]}")
        atoms.append(f"force {b} top")
        for s in SIDES:
            if s == "bottom":
                continue
            on_top = [c for c in bs if below[c] == b]
            atoms.append(f"oc {s} {b} {on_top[0] if s == 'top' and on_top else 'air'}")
    for t in TABLES:
        on_top = [c for c in bs if below[c] == t]
        atoms.append(f"oc top {t} {on_top[0] if on_top else 'air'}")
    return atoms


def goal_atoms(n: int) -> list[str]:
    bs = blocks(n)
    return [f"oc bottom {bs[i]} {bs[i + 1]}" for i in range(n - 1)] + [f"oc bottom {bs[-1]} tabler"]


def objects(n: int) -> str:
    return " ".join([*blocks(n), *TABLES, *SIDES])


def oc_like(n: int = 4):
    d = domain([schema("pick", PARAMS, PICK_PRE, PICK_ADD, PICK_DEL),
                schema("place", PARAMS, PLACE_PRE, PLACE_ADD, PLACE_DEL)], name="oc-like",
               constants="air hand")
    p = problem(objects(n), init_atoms(n), goal_atoms(n), domain_name="oc-like", name=f"oc-like-{n}")
    return d, p


def _pddl_list(atoms: list[str]) -> str:
    out = []
    for a in atoms:
        out.append(f"(not ({a[4:]}))" if a.startswith("not ") else f"({a})")
    return " ".join(out)


def oc_like_pddl(n: int = 4) -> tuple[str, str]:
    """The same task as PDDL text (domain, problem)."""
    def action(name, pre, add, delete):
        eff = _pddl_list(add) + " " + " ".join(f"(not ({d}))" for d in delete)
        return (f"(:action {name} :parameters ({PARAMS})\n"
                f"  :precondition (and {_pddl_list(pre)})\n  :effect (and {eff}))")
    dom = ("(define (domain oc-like) (:requirements :strips)\n(:constants air hand)\n"
           "(:predicates (oc ?s ?o ?x) (in ?h ?o) (force ?o ?s) (isopposite ?s ?t))\n"
           + action("pick", PICK_PRE, PICK_ADD, PICK_DEL) + "\n"
           + action("place", PLACE_PRE, PLACE_ADD, PLACE_DEL) + ")\n")
    prob = (f"(define (problem oc-like-{n}) (:domain oc-like)\n(:objects {objects(n)})\n"
            f"(:init {_pddl_list(init_atoms(n))})\n(:goal (and {_pddl_list(goal_atoms(n))})))\n")
    return dom, prob
