"""The planners pmk runs, each behind one function: PDDL text in, a plan (a list of ground
actions, lower-case names as PDDL gives them) or None out.

- pyperplan (the default, a dependency): its Python API, in-process, A* with the admissible
  h_max heuristic, so plans are shortest. Its command line is not used: it exits 0 and leaves a
  stale .soln file behind when it finds nothing.
- Fast Downward (the `fd` extra), through unified-planning and up-fast-downward, with
  its optimal configuration. unified-planning parses the PDDL itself: a second, independent
  reading of what pmk exports.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

from pmk_cli.errors import UsageError, install_hint

Plan = list[tuple[str, ...]]


def pyperplan(domain: str, problem: str, optimal: bool = True) -> Plan | None:
    """``optimal``: A* with h_max (shortest plans; the tasks of a few objects); else greedy
    best-first search with h_FF (goals of many objects: A* grows exponentially with them, and
    h_FF's plans were as short on the tests' goals)."""
    from pyperplan import grounding
    from pyperplan.heuristics.relaxation import hFFHeuristic, hMaxHeuristic
    from pyperplan.pddl.parser import Parser
    from pyperplan.search import astar_search, greedy_best_first_search

    parser = Parser(None)
    parser.domInput = domain
    parsed_domain = parser.parse_domain(read_from_file=False)
    parser.probInput = problem
    task = grounding.ground(parser.parse_problem(parsed_domain, read_from_file=False))
    _seedless(task)
    solution = astar_search(task, hMaxHeuristic(task)) if optimal else greedy_best_first_search(task, hFFHeuristic(task))
    if solution is None:
        return None
    return [tuple(op.name.strip("()").split()) for op in solution]


def _seedless(task) -> None:
    """The same plan in every process (CI diffs; `pmk show` drawing what `pmk plan` printed).
    Grounding yields operators, and the heuristics walk facts, in set order, which follows
    Python's per-process string hash seed: ties then break differently from run to run. Facts
    renamed to integers (whose hash is their value) and operators sorted make every order fixed."""
    from pyperplan.task import Operator

    number = {f: k for k, f in enumerate(sorted(task.facts))}

    def renamed(facts):
        return frozenset(number[f] for f in facts)

    task.facts = renamed(task.facts)
    task.initial_state, task.goals = renamed(task.initial_state), renamed(task.goals)
    task.operators = [Operator(op.name, renamed(op.preconditions), renamed(op.add_effects), renamed(op.del_effects))
                      for op in sorted(task.operators, key=lambda op: op.name)]


def fast_downward(domain: str, problem: str, optimal: bool = True) -> Plan | None:
    """``optimal``: Fast Downward's optimal configuration; else its satisficing one (LAMA),
    for goals of many objects, as for pyperplan."""
    try:
        import up_fast_downward  # noqa: F401 - registers the engine
        from unified_planning.engines import PlanGenerationResultStatus as Status
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import OneshotPlanner, get_environment
    except ImportError:
        raise UsageError("Fast Downward is not installed", hint=f"{install_hint('fd')}: unified-planning and up-fast-downward") from None
    env = get_environment()
    env.credits_stream = None  # no banner on our stdout
    env.error_used_name = False  # PDDL lets an object share its type's name (a lab's arm called "arm")
    with warnings.catch_warnings():  # it warns all the same, once per shared name
        warnings.simplefilter("ignore", UserWarning)
        parsed = PDDLReader().parse_problem_string(domain, problem)
    with OneshotPlanner(name="fast-downward-opt" if optimal else "fast-downward") as planner:
        result = planner.solve(parsed)
    if result.status not in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY):
        return None
    return [(a.action.name.lower(), *(str(p).lower() for p in a.actual_parameters)) for a in result.plan.actions]


PLANNERS: dict[str, Callable[..., Plan | None]] = {"pyperplan": pyperplan, "fd": fast_downward}


class CutOff(Exception):
    """The planner ran longer than it was given (`--timeout`): no plan was found within it,
    which is not to say that none exists."""


def within(seconds: float, planner: Callable[..., Plan | None], *args, **kwargs) -> Plan | None:
    """The planner's answer if it comes within ``seconds``, else CutOff. It runs in a daemon
    thread: Python cannot stop it, so a command that was cut off ends (and the thread with it),
    and `pmk serve` lets it finish in the background."""
    import threading

    out: dict[str, object] = {}

    def run() -> None:
        try:
            out["plan"] = planner(*args, **kwargs)
        except BaseException as exc:  # noqa: BLE001 - raised again in the caller's thread
            out["error"] = exc

    thread = threading.Thread(target=run, name="pmk-planner", daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        raise CutOff(f"the planner was cut off by --timeout after {seconds:g} s")
    if "error" in out:
        raise out["error"]  # type: ignore[misc]
    return out.get("plan")  # type: ignore[return-value]
