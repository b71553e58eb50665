"""Planning through unified-planning with Fast Downward (the planner JSK's pddl_planner also ran).

unified-planning parses the PDDL text this package writes, so a domain it rejects is reported as
such; Fast Downward ships as a binary in the up-fast-downward wheel, so nothing is built here.
"""
import logging
import os

from .pddl import PddlError, apply_action, applicable, domain_text, holds, problem_text

LOG = logging.getLogger(__name__)


class PlanningFailed(RuntimeError):
    """No plan: the goal is unreachable from the state (or the planner failed)."""


def _environment():
    from unified_planning.shortcuts import get_environment
    environment = get_environment()
    environment.credits_stream = None  # the engines' banners would end up in every log
    return environment


def _oneshot_engine(name):
    """The engine, with Fast Downward's intermediate task file kept in the call's own temporary
    directory: by default its translator writes output.sas to the working directory, where two
    planners running at once (two nodes, a parallel benchmark) read each other's task."""
    from unified_planning.shortcuts import OneshotPlanner
    engine = OneshotPlanner(name=name)
    base_cmd = getattr(engine, "_base_cmd", None)
    if base_cmd is not None:
        def private_sas_file(plan_filename):
            return base_cmd(plan_filename) + ["--sas-file", os.path.join(os.path.dirname(plan_filename), "output.sas")]
        engine._base_cmd = private_sas_file
    return engine


class Planner:
    def __init__(self, engine="fast-downward", timeout=30.0):
        self.engine, self.timeout = engine, timeout
        self.calls = 0

    def plan(self, problem, state=None):
        """[(action, (args...))] from `state` (default: the problem's init) to its goal."""
        from unified_planning.engines import PlanGenerationResultStatus
        from unified_planning.io import PDDLReader

        state = problem.init if state is None else frozenset(state)
        if holds(problem.goal, state, problem):
            return []
        environment = _environment()
        try:
            up_problem = PDDLReader(environment).parse_problem_string(domain_text(problem.domain),
                                                                      problem_text(problem, state))
        except Exception as error:  # the parser raises its own exception types
            raise PddlError(f"{problem.domain.source}: unified-planning cannot parse the domain: {error}") from error
        if any(environment.simplifier.simplify(goal).is_false() for goal in up_problem.goals):
            raise PlanningFailed(f"{problem.source}: unsolvable: the goal simplifies to false")
        self.calls += 1
        with _oneshot_engine(self.engine) as engine:
            result = engine.solve(up_problem, timeout=self.timeout)
        solved = (PlanGenerationResultStatus.SOLVED_SATISFICING, PlanGenerationResultStatus.SOLVED_OPTIMALLY)
        if result.status not in solved or result.plan is None:
            raise PlanningFailed(f"{problem.source}: no plan to the goal ({result.status.name.lower()})")
        plan = [(step.action.name, tuple(str(p) for p in step.actual_parameters)) for step in result.plan.actions]
        self._check(problem, state, plan)
        return plan

    @staticmethod
    def _check(problem, state, plan):
        """The planner and this package's own effect semantics must agree, or the graph would lie."""
        for name, args in plan:
            if not applicable(problem, state, name, args):
                raise PlanningFailed(f"plan step ({name} {' '.join(args)}) is not applicable by this "
                                     "package's semantics; the domain uses something they read differently")
            state = apply_action(problem, state, name, args)
        if not holds(problem.goal, state, problem):
            raise PlanningFailed("the plan does not reach the goal by this package's semantics")
