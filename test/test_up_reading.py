"""Where unified-planning's own PDDL reader covers the forms, it reads the package's task files as the
package's reader does: for every ground action, from every state of the fetch-can graph, the same
applicability and the same next state in UP's simulator, whether the problem came from UP's parse
of the text or from the package's model through UP's API."""
from itertools import product
from pathlib import Path

import pytest

from semantic_map_navigation.tasks.graph import build_graph
from semantic_map_navigation.tasks.pddl_reader import load_pddl
from semantic_map_navigation.tasks.planner import Planner
from semantic_map_navigation.tasks.up_task import UpTask, environment

TASKS = Path(__file__).resolve().parents[1] / "config" / "tasks"


def test_ups_reader_and_the_packages_model_agree_on_every_step():
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import SequentialSimulator
    domain, problem_file = TASKS / "fetch_can_domain.pddl", TASKS / "fetch_can_problem.pddl"
    problem = load_pddl(domain, problem_file)
    ours = UpTask(problem)
    parsed = PDDLReader(environment()).parse_problem(str(domain), str(problem_file))
    simulator = SequentialSimulator(parsed)
    fluents = {f.name: f for f in parsed.fluents}
    objects = {o.name: o for o in parsed.all_objects}

    def parsed_state(atoms):
        state = simulator.get_initial_state()
        values = {fluents[a[0]](*(objects[n] for n in a[1:])): parsed.environment.expression_manager.TRUE()
                  for a in atoms}
        for atom in ours.ground_atoms:
            key = fluents[atom[0]](*(objects[n] for n in atom[1:]))
            values.setdefault(key, parsed.environment.expression_manager.FALSE())
        return state.make_child(values)

    def parsed_atoms(state):
        return frozenset(a for a in ours.ground_atoms
                         if state.get_value(fluents[a[0]](*(objects[n] for n in a[1:]))).is_true())

    states = [node.state for node in build_graph(problem, Planner()).nodes]
    compared = 0
    for atoms in states:
        up_state = parsed_state(atoms)
        for action in parsed.actions:
            choices = [ours.objects_of_type(p.type.name) for p in action.parameters]
            for args in product(*choices):
                mine = ours.apply(atoms, action.name, args)
                theirs = simulator.apply(up_state, action, [objects[a] for a in args]) \
                    if simulator.is_applicable(up_state, action, [objects[a] for a in args]) else None
                assert (mine is None) == (theirs is None), (action.name, args, sorted(atoms))
                if mine is not None:
                    assert mine == parsed_atoms(theirs), (action.name, args)
                compared += 1
    assert compared > 500
