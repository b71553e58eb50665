"""The action transition graph, built by JSK's rule (paper section IV-C, Fig. 9; pddl_planner's
add-failed-nodes).

Plan from the initial state: every state on the plan is a node and every step an arc.  Then, for each
failed node (an action that can fail) and each plan found so far, at every step of that action whose
`_f` sibling's precondition holds in the state before the step, apply the `_f` action's effects:
that state is where the failure leads (a failure arc), and it is planned from in turn, its plan's
states and steps joining the graph.  Repeat until a round adds no node (build_graph's `rounds`).  Where no `_f` action
applies (its precondition fails), JSK's planner adds no arc, and neither does this.

The graph is JSK's graph: a node reached again by a later plan that goes on differently gets that
arc too (`extra_arcs`).  The state machine runs, at each node, the first action planned from it:
one action per node, its success arc and at most one failure arc.
"""
import json
import shutil
import subprocess
from dataclasses import dataclass, field
from typing import List, Optional

from ..atomic_file import atomic_open, replace_atomically
from .planner import PlanningFailed


@dataclass
class Node:
    index: int
    state: frozenset
    action: Optional[tuple] = None  # (name, args) to run here; None at the goal or a dead end
    success: Optional[int] = None
    failure: Optional[int] = None
    goal: bool = False
    dead_end: str = ""  # why no plan leaves this node


@dataclass
class TransitionGraph:
    nodes: List[Node] = field(default_factory=list)
    start: int = 0
    plans: int = 0  # planner calls it took
    extra_arcs: List[tuple] = field(default_factory=list)  # (source, target, (name, args), kind) not run

    def node_of(self, state):
        for node in self.nodes:
            if node.state == state:
                return node
        return None

    def arcs(self):
        """(source, target, action, kind) for every arc: the state machine's, then the extra ones."""
        out = []
        for node in self.nodes:
            if node.success is not None:
                out.append((node.index, node.success, node.action, "success"))
            if node.failure is not None:
                out.append((node.index, node.failure, node.action, "failure"))
        return out + list(self.extra_arcs)

    # ------------------------------------------------------------------ files
    def to_dict(self):
        return {"start": self.start, "plans": self.plans, "nodes": [
            {"index": n.index, "state": sorted(list(a) for a in n.state),
             "action": None if n.action is None else [n.action[0], list(n.action[1])],
             "success": n.success, "failure": n.failure, "goal": n.goal, "dead_end": n.dead_end}
            for n in self.nodes],
            "extra_arcs": [[source, target, [action[0], list(action[1])], kind]
                           for source, target, action, kind in self.extra_arcs]}

    @classmethod
    def from_dict(cls, data):
        nodes = [Node(n["index"], frozenset(tuple(a) for a in n["state"]),
                      None if n["action"] is None else (n["action"][0], tuple(n["action"][1])),
                      n["success"], n["failure"], n["goal"], n.get("dead_end", "")) for n in data["nodes"]]
        extra = [(source, target, (action[0], tuple(action[1])), kind)
                 for source, target, action, kind in data.get("extra_arcs", [])]
        return cls(nodes, data["start"], data.get("plans", 0), extra)

    def save(self, path):
        with atomic_open(path) as stream:
            json.dump(self.to_dict(), stream, indent=1)

    @classmethod
    def load(cls, path):
        """The graph saved at `path`; GraphFileError names the file when it is not one (e.g. truncated)."""
        try:
            with open(path, encoding="utf-8") as stream:
                return cls.from_dict(json.load(stream))
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, IndexError) as error:
            raise GraphFileError(f"{path}: not a readable transition graph ({type(error).__name__}: {error})") from error

    def to_dot(self, title="action transition graph"):
        lines = [f'digraph "{title}" {{', '  rankdir=TB; node [shape=box, style=rounded, fontsize=10];']
        for node in self.nodes:
            if node.goal:
                label, extra = "goal", ", shape=doubleoctagon"
            elif node.action is None:
                label, extra = f"dead end\\n{node.dead_end[:60]}", ", color=red"
            else:
                label, extra = f"{node.action[0]}\\n{' '.join(node.action[1])}", ""
            if node.index == self.start:
                extra += ", penwidth=2"
            lines.append(f'  n{node.index} [label="{node.index}: {label}"{extra}];')
        for source, target, _, kind in self.arcs():
            style = ' [label="fail", style=dashed, color=red, fontcolor=red]' if kind == "failure" else ""
            lines.append(f"  n{source} -> n{target}{style};")
        lines.append("}")
        return "\n".join(lines) + "\n"

    def write_dot(self, path, png_path=None):
        """DOT text, and a PNG through Graphviz's `dot` when png_path is given."""
        with atomic_open(path) as stream:
            stream.write(self.to_dot())
        if png_path is not None:
            if shutil.which("dot") is None:
                raise RuntimeError("Graphviz 'dot' is not installed (Debian package graphviz)")
            replace_atomically(png_path, lambda temporary: subprocess.run(
                ["dot", "-Tpng", str(path), "-o", temporary], check=True, capture_output=True), suffix=".png")


class GraphFileError(ValueError):
    pass


class _GraphBuilder:
    def __init__(self, problem, planner, max_nodes):
        self.problem, self.planner, self.max_nodes = problem, planner, max_nodes
        self.task = planner.task(problem)
        self.graph = TransitionGraph()
        self.plans = {}  # state -> [(state before, (name, args))] of the plan from it, or None

    def node_for(self, state):
        existing = self.graph.node_of(state)
        if existing is not None:
            return existing
        if len(self.graph.nodes) >= self.max_nodes:
            raise PlanningFailed(f"{self.problem.source}: the transition graph exceeds {self.max_nodes} nodes")
        node = Node(len(self.graph.nodes), state, goal=self.task.goal_holds(state))
        self.graph.nodes.append(node)
        return node

    def add_arc(self, source, target, action, kind):
        """An arc, once: the first success arc from a node is the one its state machine runs."""
        if kind == "success" and source.action is None:
            source.action, source.success = action, target.index
            return
        arc = (source.index, target.index, action, kind)
        runs = (kind == "success" and (source.action, source.success) == (action, target.index)) or \
            (kind == "failure" and (source.action, source.failure) == (action, target.index))
        if runs or arc in self.graph.extra_arcs:
            return
        if kind == "failure" and source.action == action and source.failure is None:
            source.failure = target.index
            return
        self.graph.extra_arcs.append(arc)

    def solve(self, state):
        """The plan from `state` (once per state; planners give one plan per state), its states and
        steps in the graph."""
        if state in self.plans:
            return self.plans[state]
        start = self.node_for(state)
        try:
            plan, states = self.planner.plan_with_states(self.problem, state)
        except PlanningFailed as error:
            start.dead_end = str(error)
            self.plans[state] = []
            return []
        steps = []
        for (name, args), before, after in zip(plan, states, states[1:]):
            self.add_arc(self.node_for(before), self.node_for(after), (name, tuple(args)), "success")
            steps.append((before, (name, tuple(args))))
        self.plans[state] = steps
        return steps

    def failures(self, steps, failed):
        """The states plans reach when `failed` fails at its steps in `steps` (JSK's make-failed-condition)."""
        failure = self.problem.domain.failure_action(failed)
        out = []
        for before, (name, args) in steps:
            if name != failed or failure is None:
                continue
            after = self.task.apply(before, failure.name, args)
            if after is not None:  # the _f action's own precondition holds
                out.append((before, (name, args), after))
        return out

    def build(self, rounds):
        results = [self.solve(self.problem.init)]
        seen = {self.problem.init}
        count = -1
        while count != len(self.graph.nodes):
            if rounds == "complete":
                count = len(self.graph.nodes)
            for failed in self.problem.failed_nodes:
                if rounds == "jsk":  # add-failed-nodes counts before each failed node's pass
                    count = len(self.graph.nodes)
                new = []
                for steps in results:
                    for before, action, after in self.failures(steps, failed):
                        plan = self.solve(after)
                        self.add_arc(self.node_for(before), self.node_for(after), action, "failure")
                        if after not in seen:
                            seen.add(after)
                            new.append(plan)
                results = new + results
            if not self.problem.failed_nodes:
                break
        return self.graph


ROUNDS = ("complete", "jsk")


def graph_rounds(value):
    """The --rounds / ~graph_rounds value; ValueError names the choices."""
    if value not in ROUNDS:
        raise ValueError(f"expected one of {', '.join(ROUNDS)}, got '{value}'")
    return value


def build_graph(problem, planner, max_nodes=200, rounds="complete"):
    """The graph by JSK's rule.  `rounds`: "complete" repeats until a whole round over the failed
    nodes adds no node; "jsk" stops, as pddl_planner's add-failed-nodes does, as soon as the last
    failed node's pass adds none, so with several failed nodes a failure state found by an earlier
    pass may get no failure arcs of its own."""
    graph_rounds(rounds)
    calls_before = planner.calls
    graph = _GraphBuilder(problem, planner, max_nodes).build(rounds)
    graph.plans = planner.calls - calls_before
    return graph
