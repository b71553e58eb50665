"""Task compiler: PDDL and EusLisp task files, the transition graph, the state machine."""
import threading
import time
from pathlib import Path

import pytest

import semantic_map_navigation.tasks.executor as executor_module
from semantic_map_navigation.tasks.executor import Hooks, TaskExecutor
from semantic_map_navigation.tasks.graph import TransitionGraph, build_graph
from semantic_map_navigation.tasks.pddl_model import PddlError
from semantic_map_navigation.tasks.pddl_reader import load_pddl
from semantic_map_navigation.tasks.planner import Planner
from semantic_map_navigation.tasks.roseus_task import load_roseus_task
from semantic_map_navigation.tasks.up_task import UpTask

ROOT = Path(__file__).resolve().parents[1]
DOMAIN = ROOT / "config" / "tasks" / "fetch_can_domain.pddl"
PROBLEM = ROOT / "config" / "tasks" / "fetch_can_problem.pddl"
FRIDGE, TABLE, CAN = "room73b2-hitachi-fiesta-refrigerator", "room73b2-karimoku-table", "georgia-coffee-can"


@pytest.fixture(scope="module")
def problem():
    return load_pddl(DOMAIN, PROBLEM)


@pytest.fixture(scope="module")
def graph(problem):
    return build_graph(problem, Planner())


def arcs_by_action(graph):
    out = {}
    for source, target, action, kind in graph.arcs():
        out.setdefault((action[0], action[1][0]), []).append((source, target, kind))
    return out


# ---------------------------------------------------------------------- reading

def test_failed_nodes_default_to_actions_with_failure_siblings(problem):
    assert problem.failed_nodes == ["find-object", "approach-to", "open-door", "place-object"]
    assert "find-object_f" not in problem.domain.planning_actions()


def test_effects_with_forall_and_when(problem):
    task = UpTask(problem)
    state = problem.init | {("found", FRIDGE), ("at", "table-front-spot")}
    after = task.apply(state, "approach-to", (FRIDGE, "fridge-front-spot"))
    assert ("at", "fridge-front-spot") in after and ("at", "table-front-spot") not in after
    failed = task.apply(state, "approach-to_f", (FRIDGE, "fridge-front-spot"))
    assert ("found", FRIDGE) not in failed and not any(atom[0] == "at" for atom in failed)
    # the precondition is checked: no approach to where the robot already is
    assert task.apply(after, "approach-to", (FRIDGE, "fridge-front-spot")) is None
    assert not task.applicable(after, "approach-to", (FRIDGE, "fridge-front-spot"))


def test_euslisp_task_file_reads_as_the_pddl_files(problem):
    eus = load_roseus_task(ROOT / "test" / "euslisp" / "fetch-can-task.l")
    assert (eus.init, eus.goal, eus.objects) == (problem.init, problem.goal, problem.objects)
    assert eus.domain.actions == problem.domain.actions
    assert eus.failed_nodes == problem.failed_nodes  # from *failed-nodes*


@pytest.mark.parametrize("domain_text, problem_text, words", [
    ("(define (domain d) (:predicates (p))", None, "never closed"),
    (None, "(define (problem p) (:domain fetch-can) (:objects a - furniture) (:init (flying a)) (:goal (found a)))",
     "unknown predicate 'flying'"),
    (None, "(define (problem p) (:domain fetch-can) (:objects a - sofa) (:init) (:goal (found a)))",
     "unknown type 'sofa'"),
    ("(define (domain d) (:predicates (p)) (:action a :parameters () :precondition (q) :effect (p)))",
     "(define (problem x) (:domain d) (:objects) (:init) (:goal (p)))", "unknown predicate 'q'"),
])
def test_bad_task_files_are_reported(tmp_path, domain_text, problem_text, words):
    domain_path, problem_path = DOMAIN, PROBLEM
    if domain_text is not None:
        domain_path = tmp_path / "domain.pddl"
        domain_path.write_text(domain_text)
    if problem_text is not None:
        problem_path = tmp_path / "problem.pddl"
        problem_path.write_text(problem_text)
    with pytest.raises(PddlError, match=words):
        load_pddl(domain_path, problem_path)


def test_unknown_failed_node_is_reported():
    with pytest.raises(PddlError, match="failed node 'fly' is not an action"):
        load_pddl(DOMAIN, PROBLEM, failed_nodes=["fly"])


# ---------------------------------------------------------------------- the graph

def test_graph_has_the_fridge_task_arcs(graph):
    arcs = arcs_by_action(graph)
    start = graph.nodes[graph.start]
    assert start.action == ("find-object", (FRIDGE,))
    # find-object fails into look-around, which leads on to the approach that find-object leads to
    (_, found, _), (_, not_found, kind) = sorted(arcs[("find-object", FRIDGE)][:2], key=lambda a: a[2] != "success")
    assert kind == "failure" and graph.nodes[not_found].action == ("look-around", (FRIDGE,))
    assert graph.nodes[not_found].success == found
    assert graph.nodes[not_found].failure is None  # no failure sibling: the executor retries it
    # a failed approach or a door that does not open goes back to finding the fridge
    assert graph.nodes[found].action[0] == "approach-to" and graph.nodes[found].failure == graph.start
    opening = graph.nodes[graph.nodes[found].success]
    assert opening.action[0] == "open-door" and opening.failure == graph.start
    # every failure arc leaves a failed node's action, and the goal is reachable along success arcs
    assert {action[0] for _, _, action, kind in graph.arcs() if kind == "failure"} == \
        {"find-object", "approach-to", "open-door", "place-object"}
    node, seen = graph.nodes[graph.start], set()
    while not node.goal:
        assert node.index not in seen and node.action is not None
        seen.add(node.index)
        node = graph.nodes[node.success]
    assert (("on", CAN, TABLE) in node.state) and ("door-open", FRIDGE) not in node.state


def test_graph_round_trips_through_json_and_dot(graph, tmp_path):
    graph.save(tmp_path / "g.json")
    again = TransitionGraph.load(tmp_path / "g.json")
    assert again.arcs() == graph.arcs() and [n.state for n in again.nodes] == [n.state for n in graph.nodes]
    dot = graph.to_dot()
    assert dot.count("->") == len(graph.arcs()) and dot.count("style=dashed") == sum(
        kind == "failure" for *_, kind in graph.arcs())


def _graph_arcs_from(directory):
    import os
    os.chdir(directory)  # in a pool worker: every planner shares this working directory
    return build_graph(load_pddl(DOMAIN, PROBLEM), Planner()).arcs()


def test_planners_running_at_once_in_one_directory_do_not_mix_their_tasks(graph, tmp_path):
    from multiprocessing import get_context
    with get_context("spawn").Pool(2) as pool:
        results = pool.map(_graph_arcs_from, [str(tmp_path)] * 6, chunksize=1)
    assert all(arcs == graph.arcs() for arcs in results)
    assert list(tmp_path.iterdir()) == []  # and nothing is left behind there


def test_unsolvable_problem_gives_a_dead_end(tmp_path):
    problem_path = tmp_path / "p.pddl"
    problem_path.write_text(PROBLEM.read_text().replace("(has-door room73b2-hitachi-fiesta-refrigerator)", ""))
    unsolvable = load_pddl(DOMAIN, problem_path)  # the can is in a fridge with no door to open
    graph = build_graph(unsolvable, Planner())
    assert len(graph.nodes) == 1 and graph.nodes[0].action is None and "no plan" in graph.nodes[0].dead_end
    outcome = TaskExecutor(graph, {}).run()
    assert outcome.status == "failed" and "no plan" in outcome.message


# ---------------------------------------------------------------------- the state machine

class Script:
    """Fake actions: each call pops the next scripted result for that action name."""

    def __init__(self, results, default=True):
        self.results, self.default, self.calls = {k: list(v) for k, v in results.items()}, default, []

    def table(self, names):
        def make(name):
            def action(*args, context):
                self.calls.append(name)
                queue = self.results.get(name)
                result = queue.pop(0) if queue else self.default
                if isinstance(result, Exception):
                    raise result
                if result == "hang":
                    while not context.should_stop():
                        time.sleep(0.01)
                    return False
                return result
            return action
        return {name: make(name) for name in names}


ACTIONS = ["find-object", "look-around", "approach-to", "open-door", "grasp-object", "close-door", "place-object"]


def test_executor_follows_failure_arcs(graph):
    script = Script({"find-object": [False], "approach-to": [True]})
    states = []
    outcome = TaskExecutor(graph, script.table(ACTIONS), on_state=lambda n, a, p: states.append(p)).run()
    assert outcome.status == "succeeded"
    assert script.calls[:3] == ["find-object", "look-around", "approach-to"]
    assert states[-1] == "goal" and "running" in states


def test_executor_retries_then_fails_without_a_failure_arc(graph):
    script = Script({"find-object": [False], "look-around": [False, False, False]})
    outcome = TaskExecutor(graph, script.table(ACTIONS), max_retries=2).run()
    assert outcome.status == "failed" and script.calls.count("look-around") == 3
    assert "look-around failed 3 times" in outcome.message


def test_an_action_that_raises_takes_the_failure_transition(graph):
    script = Script({"find-object": [RuntimeError("camera silent")]})
    outcome = TaskExecutor(graph, script.table(ACTIONS)).run()
    assert outcome.status == "succeeded"
    assert outcome.steps[0].outcome == "error" and "camera silent" in outcome.steps[0].message
    assert outcome.steps[1].action[0] == "look-around"


def test_an_action_that_hangs_times_out(graph):
    script = Script({"find-object": ["hang"]})
    outcome = TaskExecutor(graph, script.table(ACTIONS), timeouts={"find-object": 0.2}).run()
    assert outcome.steps[0].outcome == "timed-out" and outcome.status == "succeeded"


def test_an_action_that_gives_up_at_its_deadline_times_out_too(graph, monkeypatch):
    # The action's deadline comes well before the executor stops waiting for it, so the action
    # returns its failure first: the race that a deadline and a join of the same length leave open.
    original = executor_module.ActionContext
    monkeypatch.setattr(executor_module, "ActionContext", lambda timeout, event: original(timeout - 0.15, event))
    script = Script({"find-object": ["hang"]})
    outcome = TaskExecutor(graph, script.table(ACTIONS), timeouts={"find-object": 0.2}).run()
    assert outcome.steps[0].outcome == "timed-out" and outcome.status == "succeeded"


def test_failure_cycles_are_bounded(graph):
    script = Script({"approach-to": [False] * 10})
    outcome = TaskExecutor(graph, script.table(ACTIONS), max_failures_per_node=2).run()
    assert outcome.status == "failed" and "approach-to failed 3 times in this task" in outcome.message


def test_preemption_stops_the_task(graph):
    script = Script({"find-object": ["hang"]})
    executor = TaskExecutor(graph, script.table(ACTIONS), hooks=Hooks(after_init=lambda e: None))
    threading.Timer(0.2, executor.preempt).start()
    outcome = executor.run()
    assert outcome.status == "preempted" and len(outcome.steps) == 1


def test_missing_action_implementations_are_named(graph):
    with pytest.raises(ValueError, match="no implementation for action.*look-around"):
        TaskExecutor(graph, Script({}).table([a for a in ACTIONS if a != "look-around"]))
