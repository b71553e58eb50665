"""JSK roseus task scripts read as they are (fixtures in test/euslisp/tasks, written in the form of
jsk_planning's pddl_planner demos), JSK's failure rule, and the planner choice."""
import subprocess
from collections import Counter
from pathlib import Path

import pytest

from semantic_map_navigation.tasks.graph import build_graph
from semantic_map_navigation.tasks.pddl_model import PddlError
from semantic_map_navigation.tasks.pddl_reader import load_pddl
from semantic_map_navigation.tasks.planner import Planner, planner_kind
from semantic_map_navigation.tasks.roseus_task import load_roseus_task

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "test" / "euslisp" / "tasks"
TIDY_CUP, ERRAND = TASKS / "tidy-cup-task.l", TASKS / "errand-task.l"


def read(path):
    lines = []
    return load_roseus_task(path, report=lines.append), lines


def failure_arcs(graph):
    return sorted((action, graph.nodes[source].state) for source, _, action, kind in graph.arcs() if kind == "failure")


# ---------------------------------------------------------------------- reading a script as it is

def test_a_roseus_script_is_read_with_what_belongs_to_roseus_skipped():
    problem, lines = read(TIDY_CUP)
    said = "\n".join(lines)
    for skipped in ("skipped the '#!/usr/bin/env roseus' line", "package://pddl_planner/src/eus-pddl-client.l",
                    "(pddl-plan-to-graph ...): recorded", "(ros::has-param ...)", "(pprint ...)"):
        assert skipped in said
    assert len(lines) == len(set(lines)), "one line per thing skipped"
    # grouped parameters ((?FROM ?TO spot)), objects given as (NAME . type)
    assert problem.domain.actions["move-to"].parameters == [("?from", "spot"), ("?to", "spot")]
    assert ("cup", "item") in problem.objects
    # objects the domain's actions name but only the problem declares become constants
    assert {"home", "cupboard-front", "lost"} <= {name for name, _ in problem.domain.constants}
    assert "constants: home, cupboard-front, sink-front, lost" in said
    assert problem.failed_nodes == ["move-to"]
    assert problem.goal == ("and", ("in-sink", "cup"), ("shut",), ("at", "home"))


def test_the_failure_rule_checks_the_failure_actions_own_precondition(tmp_path):
    graph = build_graph(read(TIDY_CUP)[0], Planner())
    assert (len(graph.nodes), len(graph.arcs())) == (11, 13)
    failures = failure_arcs(graph)
    assert len(failures) == 3 and all(action[1][1] != "home" for action, _ in failures)
    # the way home cannot fail ((NOT (= ?TO HOME)) in move-to_f): without that precondition it can
    unguarded = tmp_path / TIDY_CUP.name
    unguarded.write_text(TIDY_CUP.read_text().replace("(NOT (= ?TO HOME)) ", ""))
    (tmp_path / "tidy-cup-helpers.l").write_text((TASKS / "tidy-cup-helpers.l").read_text())
    more = failure_arcs(build_graph(read(unguarded)[0], Planner()))
    assert len(more) > 3 and any(action[1][1] == "home" for action, _ in more)


def test_the_remaining_constructs_and_the_first_planning_call_as_the_task():
    problem, lines = read(ERRAND)
    said = "\n".join(lines)
    assert problem.name == "fetch-parcel"  # the first call's problem, with the goal it had then
    assert problem.goal == ("and", ("carry", "parcel"), ("at", "hall"))
    assert "the script plans 2 problems; the task is the first, 'fetch-parcel'" in said
    assert problem.failed_nodes == ["open"]  # from add-failed-nodes, ':debug' and nil dropped
    assert "skipped failed-node entry ':debug'" in said
    assert {("lies", "parcel", "garden"), ("behind", "main-door", "garden")} <= problem.init
    assert not any(atom[0] == "not" for atom in problem.init)  # (NOT (OPEN MAIN-DOOR)) is the closed world
    assert {"key", "main-door", "hall"} <= {name for name, _ in problem.domain.constants}
    assert "(ros::exit): the rest of the script is not evaluated" in said  # the unknown call after it never ran
    assert "(exec-smach-with-spin ...)" in said
    graph = build_graph(problem, Planner())  # every plan is checked step by step in the simulator
    assert any(node.goal for node in graph.nodes)
    (jammed,) = [graph.nodes[target] for _, target, action, kind in graph.arcs()
                 if kind == "failure" and action[0] == "open" and graph.nodes[_].state >= {("carry", "key")}][:1]
    assert ("lies", "key", "hall") in jammed.state and ("carry", "key") not in jammed.state  # forall / when


def test_the_bare_form_without_planning_calls_still_reads():
    problem, _ = read(ROOT / "test" / "euslisp" / "fetch-can-task.l")
    assert problem.failed_nodes == ["find-object", "approach-to", "open-door", "place-object"]


@pytest.mark.parametrize("line, words", [
    ('(load "package://semantic_map_navigation/no-such-file.l")', "no-such-file.l does not exist"),
    ('(require :helper "package://no_such_package_anywhere/helper.l")',
     "ROS package 'no_such_package_anywhere' not found"),
    ('(load "missing-helper.l")', "cannot find file 'missing-helper.l'"),
])
def test_a_needed_file_that_is_missing_is_named(tmp_path, line, words):
    script = tmp_path / "task.l"
    script.write_text(TIDY_CUP.read_text().replace('(load "tidy-cup-helpers.l")', line))
    with pytest.raises(PddlError, match=words) as error:
        read(script)
    assert "task.l:7:1" in str(error.value)


def test_a_script_with_two_problems_and_no_planning_call_is_refused(tmp_path):
    script = tmp_path / "task.l"
    text = TIDY_CUP.read_text().replace("(pddl-plan-to-graph nil", "(list nil").replace("(pprint *result*)", "")
    script.write_text(text + "\n(setq *other* (copy-object *problem*))\n")
    (tmp_path / "tidy-cup-helpers.l").write_text((TASKS / "tidy-cup-helpers.l").read_text())
    with pytest.raises(PddlError, match="makes no planning call and needs exactly one pddl-domain and one "
                                        "pddl-problem in global variables, found 1 and 2"):
        read(script)


def test_pddl_text_promotes_objects_the_domain_names_to_constants(tmp_path):
    domain = tmp_path / "d.pddl"
    domain.write_text("(define (domain d) (:types spot) (:predicates (at ?s - spot))"
                      " (:action home :parameters () :precondition (and) :effect (at base)))")
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain d) (:objects base other - spot) (:init) (:goal (at base)))")
    loaded = load_pddl(domain, problem)
    assert loaded.domain.constants == [("base", "spot")] and loaded.objects == [("other", "spot")]
    assert Planner().plan(loaded) == [("home", ())]


# ---------------------------------------------------------------------- the planner choice

def test_both_planners_give_graphs_whose_plans_check():
    problem = read(TIDY_CUP)[0]
    shapes = {kind: Counter(kind for *_, kind in build_graph(problem, Planner(kind)).arcs())
              for kind in ("optimal", "satisficing")}
    assert shapes["optimal"] == Counter(success=10, failure=3)
    assert shapes["satisficing"]["success"] >= 10
    with pytest.raises(ValueError, match="expected one of optimal, satisficing"):
        planner_kind("fastest")


def test_task_graph_runs_a_roseus_script_as_it_is(tmp_path):
    result = subprocess.run(["rosrun", "semantic_map_navigation", "task_graph", str(TIDY_CUP), "--planner", "optimal",
                             "--json", str(tmp_path / "g.json")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "11 nodes, 13 arcs" in result.stdout
    assert "skipped the '#!/usr/bin/env roseus' line" in result.stderr and (tmp_path / "g.json").exists()
    refused = subprocess.run(["rosrun", "semantic_map_navigation", "task_graph", str(TIDY_CUP), "--planner", "fast"],
                             capture_output=True, text=True, timeout=60)
    assert refused.returncode == 2 and "--planner: invalid choice: 'fast'" in refused.stderr


def test_jsks_loop_stops_early_with_several_failed_nodes():
    """pddl_planner's add-failed-nodes ends when the last failed node's pass adds no node: in the
    fetch-can task (four failed nodes) the state after a failed table approach then gets no failure
    arcs of its own; the default repeats whole rounds."""
    problem = load_pddl(ROOT / "config" / "tasks" / "fetch_can_domain.pddl",
                        ROOT / "config" / "tasks" / "fetch_can_problem.pddl")
    complete = build_graph(problem, Planner())
    jsk = build_graph(problem, Planner(), rounds="jsk")
    assert (len(complete.nodes), len(complete.arcs())) == (14, 21)
    assert (len(jsk.nodes), len(jsk.arcs())) == (13, 18)
    assert {n.state for n in jsk.nodes} < {n.state for n in complete.nodes}
    with pytest.raises(ValueError, match="expected one of complete, jsk"):
        build_graph(problem, Planner(), rounds="some")


def test_a_list_left_open_at_the_end_is_closed_there_as_eusLisp_does(tmp_path):
    script = tmp_path / "task.l"
    text = TIDY_CUP.read_text()
    script.write_text(text[:text.rindex("(ros::exit))")] + "(ros::exit)\n")  # the last (when ... never closed
    (tmp_path / "tidy-cup-helpers.l").write_text((TASKS / "tidy-cup-helpers.l").read_text())
    problem, lines = read(script)
    assert problem.name == "tidy_cup"
    assert any("the list opened here is never closed; EusLisp closes it" in line for line in lines)
