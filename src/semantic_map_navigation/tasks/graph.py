"""The action transition graph, built by JSK's rule (paper section IV-C, Fig. 9).

Plan from the initial state; every state on the plan is a node and every step a success arc.  For
each step whose action is a failed node, apply its `_f` sibling's effects to the state before the
step: that state is where a failure leads (a failure arc), and it is planned from in turn.  Repeat
until no new arcs appear.  A node keeps the first action planned from it, so the graph is a state
machine: one action per node, one success and at most one failure transition.
"""
import json
import shutil
import subprocess
from dataclasses import dataclass, field
from typing import List, Optional

from ..atomic_file import atomic_open, replace_atomically
from .pddl import apply_action, holds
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

    def node_of(self, state):
        for node in self.nodes:
            if node.state == state:
                return node
        return None

    def arcs(self):
        """(source, target, action, kind) for every arc."""
        out = []
        for node in self.nodes:
            if node.success is not None:
                out.append((node.index, node.success, node.action, "success"))
            if node.failure is not None:
                out.append((node.index, node.failure, node.action, "failure"))
        return out

    # ------------------------------------------------------------------ files
    def to_dict(self):
        return {"start": self.start, "plans": self.plans, "nodes": [
            {"index": n.index, "state": sorted(list(a) for a in n.state),
             "action": None if n.action is None else [n.action[0], list(n.action[1])],
             "success": n.success, "failure": n.failure, "goal": n.goal, "dead_end": n.dead_end}
            for n in self.nodes]}

    @classmethod
    def from_dict(cls, data):
        nodes = [Node(n["index"], frozenset(tuple(a) for a in n["state"]),
                      None if n["action"] is None else (n["action"][0], tuple(n["action"][1])),
                      n["success"], n["failure"], n["goal"], n.get("dead_end", "")) for n in data["nodes"]]
        return cls(nodes, data["start"], data.get("plans", 0))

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


def build_graph(problem, planner, max_nodes=200):
    graph = TransitionGraph()
    graph.nodes.append(Node(0, problem.init))
    frontier = [0]
    expanded = set()
    calls_before = planner.calls

    def node_for(state):
        existing = graph.node_of(state)
        if existing is not None:
            return existing, False
        if len(graph.nodes) >= max_nodes:
            raise PlanningFailed(f"{problem.source}: the transition graph exceeds {max_nodes} nodes")
        node = Node(len(graph.nodes), state)
        graph.nodes.append(node)
        return node, True

    while frontier:
        index = frontier.pop(0)
        if index in expanded:
            continue
        start = graph.nodes[index]
        if holds(problem.goal, start.state, problem):
            start.goal = True
            expanded.add(index)
            continue
        try:
            plan = planner.plan(problem, start.state)
        except PlanningFailed as error:
            start.dead_end = str(error)
            expanded.add(index)
            continue
        current = start
        for name, args in plan:
            if current.index in expanded and current is not start:
                break  # joined a part of the graph planned before: keep its choice
            expanded.add(current.index)
            after, _ = node_for(apply_action(problem, current.state, name, args))
            current.action, current.success = (name, tuple(args)), after.index
            failure = problem.domain.failure_action(name)
            if name in problem.failed_nodes and failure is not None:
                failed, _ = node_for(apply_action(problem, current.state, failure.name, args))
                current.failure = failed.index
                if failed.index not in expanded:
                    frontier.append(failed.index)
            current = after
        if current.index not in expanded:
            frontier.append(current.index)
    graph.plans = planner.calls - calls_before
    return graph
