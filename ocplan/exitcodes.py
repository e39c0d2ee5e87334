"""Process exit codes of the ``ocplan`` command, documented in the README.

=====  ==============================================================
code   meaning
=====  ==============================================================
0      success: a plan was found / the plan is valid
1      the plan is invalid (``ocplan validate``, ``solve --validate``)
2      input or usage error: missing file, syntax error, bad argument
3      unsupported PDDL feature (e.g. ``:conditional-effects``)
10     proven unsolvable: the reachable state space holds no goal state
11     no plan found, but unsolvability is not proven (incomplete search)
20     time limit reached
21     memory limit reached (--memory-limit, or the process ran out of memory)
70     internal error (a bug in ocplan: please report it)
=====  ==============================================================
"""

SUCCESS = 0
PLAN_INVALID = 1
INPUT_ERROR = 2
UNSUPPORTED = 3
UNSOLVABLE = 10
UNSOLVED_INCOMPLETE = 11
TIMEOUT = 20
MEMOUT = 21
INTERNAL_ERROR = 70

#: The exit code of each search status (``ocplan.search.result.Status`` values).
STATUS_EXIT = {
    "solved": SUCCESS,
    "solved-optimally": SUCCESS,
    "unsolvable": UNSOLVABLE,
    "unsolved": UNSOLVED_INCOMPLETE,
    "timeout": TIMEOUT,
    "memout": MEMOUT,
}
