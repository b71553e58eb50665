"""Planning through unified-planning with Fast Downward (the planner family JSK's pddl_planner ran).

Two configurations: "optimal" (Fast Downward's A* with LM-cut, or with the blind heuristic where
the task has conditional effects: shortest plans, the same from a state every time; JSK's published
graphs are what JSK's failure rule gives on such plans) and
"satisficing" (lama-first: faster on large tasks, plans that may be longer).  Fast Downward ships
as a binary in the up-fast-downward wheel, so nothing is built here.
"""
import contextlib
import logging
import os
import tempfile
import threading

from .pddl_model import PddlError
from .up_task import UpTask, environment

LOG = logging.getLogger(__name__)

ENGINES = {"optimal": "fast-downward-opt", "satisficing": "fast-downward"}
DEFAULT_PLANNER = "optimal"
_WORKING_DIRECTORY = threading.Lock()


class PlanningFailed(RuntimeError):
    """No plan: the goal is unreachable from the state (or the planner failed)."""


def planner_kind(value):
    """The --planner / ~planner value: optimal or satisficing; ValueError names the choices."""
    if value not in ENGINES:
        raise ValueError(f"expected one of {', '.join(ENGINES)}, got '{value}'")
    return value


@contextlib.contextmanager
def _private_working_directory():
    """Fast Downward's translator writes output.sas into the working directory, where two planners
    running at once (two nodes, a parallel benchmark started in one folder) would read each other's
    task: each call runs in a fresh directory of its own."""
    with _WORKING_DIRECTORY, tempfile.TemporaryDirectory(prefix="planner-") as directory:
        previous = os.getcwd()
        os.chdir(directory)
        try:
            yield
        finally:
            os.chdir(previous)


class Planner:
    def __init__(self, kind=DEFAULT_PLANNER, timeout=30.0):
        self.kind, self.timeout = planner_kind(kind), timeout
        self.calls = 0
        self._tasks = {}

    def task(self, problem):
        """The problem's UP form and simulator, built once per problem."""
        key = id(problem)
        if key not in self._tasks:
            self._tasks[key] = (problem, UpTask(problem))
        return self._tasks[key][1]

    def _engine(self, up_problem):
        """The engine's name and parameters.  Fast Downward's optimal engine (LM-cut) takes no
        conditional or universal effects; where the task has them, A* with the blind heuristic,
        also optimal, searches instead."""
        name = ENGINES[self.kind]
        if self.kind == "optimal" and not environment().factory.engine(name).supports(up_problem.kind):
            return ENGINES["satisficing"], {"fast_downward_search_config": "astar(blind())"}
        return name, {}

    def plan(self, problem, state=None):
        """[(action, (args...))] from `state` (default: the problem's init) to its goal."""
        return self.plan_with_states(problem, state)[0]

    def plan_with_states(self, problem, state=None):
        """The plan and the states it passes through (the start first, the goal last), as UP's
        simulator replays it: a plan that does not replay to the goal is refused."""
        from unified_planning.engines import PlanGenerationResultStatus
        from unified_planning.shortcuts import OneshotPlanner

        task = self.task(problem)
        state = problem.init if state is None else frozenset(state)
        if task.goal_holds(state):
            return [], [state]
        up_problem = task.up_problem(state)
        if any(environment().simplifier.simplify(goal).is_false() for goal in up_problem.goals):
            raise PlanningFailed(f"{problem.source}: unsolvable: the goal simplifies to false")
        self.calls += 1
        name, params = self._engine(up_problem)
        with _private_working_directory(), OneshotPlanner(name=name, params=params) as engine:
            result = engine.solve(up_problem, timeout=self.timeout)
        solved = (PlanGenerationResultStatus.SOLVED_SATISFICING, PlanGenerationResultStatus.SOLVED_OPTIMALLY)
        if result.status not in solved or result.plan is None:
            raise PlanningFailed(f"{problem.source}: no plan to the goal ({result.status.name.lower()})")
        plan = [(step.action.name, tuple(str(p) for p in step.actual_parameters)) for step in result.plan.actions]
        return plan, self._replay(task, problem, state, plan)

    @staticmethod
    def _replay(task, problem, state, plan):
        """The states of the plan; each step must apply and the last state be a goal."""
        states = [state]
        for name, args in plan:
            after = task.apply(states[-1], name, args)
            if after is None:
                raise PlanningFailed(f"{problem.source}: plan step ({name} {' '.join(args)}) is not applicable")
            states.append(after)
        if not task.goal_holds(states[-1]):
            raise PlanningFailed(f"{problem.source}: the plan does not reach the goal")
        return states


__all__ = ["DEFAULT_PLANNER", "ENGINES", "PddlError", "Planner", "PlanningFailed", "planner_kind"]
