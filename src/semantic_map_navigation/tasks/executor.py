"""The state machine made from an action transition graph, and its runner.

Each node runs its action; success follows the success arc, failure the failure arc, and a node
with no failure arc retries itself (up to `max_retries`) before the task fails.  Every action runs
with a timeout; an action that raises, times out or returns something other than True counts as
failed.  Hooks (after_init, before_run, after_run) and a state callback let a node publish what is
running; `preempt()` stops the task between actions and asks the running one to stop.
"""
import logging
import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

LOG = logging.getLogger(__name__)


class ActionContext:
    """What an action gets besides its arguments: its deadline and whether it should stop."""

    def __init__(self, timeout, preempt_event):
        self.deadline = time.monotonic() + timeout
        self.timeout = timeout
        self._stop = threading.Event()
        self._preempt = preempt_event

    def should_stop(self):
        return self._stop.is_set() or self._preempt.is_set() or time.monotonic() > self.deadline

    def stop(self):
        self._stop.set()


@dataclass
class Step:
    node: int
    action: tuple
    outcome: str  # succeeded | failed | timed-out | error
    message: str
    seconds: float


@dataclass
class Outcome:
    status: str  # succeeded | failed | preempted
    node: int  # where it ended
    message: str
    steps: List[Step] = field(default_factory=list)

    def failed_actions(self):
        return [step.action[0] for step in self.steps if step.outcome != "succeeded"]


@dataclass
class Hooks:
    after_init: Optional[Callable] = None  # (executor)
    before_run: Optional[Callable] = None  # (node, action)
    after_run: Optional[Callable] = None  # (node, action, step)


class TaskExecutor:
    def __init__(self, graph, actions: Dict[str, Callable], timeouts=None, default_timeout=300.0,
                 max_retries=2, max_steps=100, max_failures_per_node=3, hooks=None, on_state=None):
        missing = sorted({n.action[0] for n in graph.nodes if n.action is not None} - set(actions))
        if missing:
            raise ValueError(f"no implementation for action(s) {', '.join(missing)}")
        self.graph, self.actions = graph, actions
        self.timeouts = dict(timeouts or {})
        self.default_timeout, self.max_retries, self.max_steps = default_timeout, max_retries, max_steps
        self.max_failures_per_node = max_failures_per_node  # bounds cycles through failure arcs too
        self.hooks = hooks or Hooks()
        self.on_state = on_state
        self._preempt = threading.Event()
        if self.hooks.after_init:
            self.hooks.after_init(self)

    def preempt(self):
        self._preempt.set()

    def _report(self, node, action, phase):
        if self.on_state is not None:
            self.on_state(node, action, phase)

    def _run_action(self, node):
        name, args = node.action
        timeout = self.timeouts.get(name, self.default_timeout)
        context = ActionContext(timeout, self._preempt)
        box = {}

        def target():
            try:
                box["result"] = self.actions[name](*args, context=context)
            except Exception as error:  # an action's own failure must become a failure transition
                LOG.exception("action %s raised", name)
                box["error"] = f"{type(error).__name__}: {error}"

        started = time.monotonic()
        worker = threading.Thread(target=target, name=f"action-{name}", daemon=True)
        worker.start()
        worker.join(timeout)
        seconds = time.monotonic() - started
        if worker.is_alive():
            context.stop()
            worker.join(5.0)
            return Step(node.index, node.action, "timed-out", f"no result within {timeout:.0f} s", seconds)
        if "error" in box:
            return Step(node.index, node.action, "error", box["error"], seconds)
        result = box.get("result")
        ok, message = (result if isinstance(result, tuple) else (result, ""))
        if ok is not True and time.monotonic() > context.deadline:
            # it gave up because its context's deadline passed (should_stop), just before join's
            # timeout ran out: that is a timeout too, whichever thread got there first
            said = f": it said {message}" if message else ""
            return Step(node.index, node.action, "timed-out", f"no result within {timeout:.0f} s{said}", seconds)
        return Step(node.index, node.action, "succeeded" if ok is True else "failed", str(message), seconds)

    def run(self):
        node = self.graph.nodes[self.graph.start]
        steps, retries, failures = [], 0, {}
        while True:
            if node.goal:
                self._report(node, None, "goal")
                return Outcome("succeeded", node.index, "goal reached", steps)
            if node.action is None:
                self._report(node, None, "dead-end")
                return Outcome("failed", node.index, f"no plan from node {node.index}: {node.dead_end}", steps)
            if self._preempt.is_set():
                return Outcome("preempted", node.index, "preempted", steps)
            if len(steps) >= self.max_steps:
                return Outcome("failed", node.index, f"gave up after {self.max_steps} actions", steps)
            if self.hooks.before_run:
                self.hooks.before_run(node, node.action)
            self._report(node, node.action, "running")
            step = self._run_action(node)
            steps.append(step)
            LOG.debug("node %d (%s %s): %s %s", node.index, node.action[0], " ".join(node.action[1]),
                      step.outcome, step.message)
            if self.hooks.after_run:
                self.hooks.after_run(node, node.action, step)
            if self._preempt.is_set():
                return Outcome("preempted", node.index, f"preempted during {node.action[0]}", steps)
            if step.outcome == "succeeded":
                node, retries = self.graph.nodes[node.success], 0
                continue
            failures[node.index] = failures.get(node.index, 0) + 1
            if failures[node.index] > self.max_failures_per_node:
                self._report(node, node.action, "failed")
                return Outcome("failed", node.index, f"{node.action[0]} failed {failures[node.index]} times "
                               f"in this task: {step.message}", steps)
            if node.failure is not None:
                node, retries = self.graph.nodes[node.failure], 0
            elif retries < self.max_retries:
                retries += 1
                LOG.info("node %d: retry %d of %d", node.index, retries, self.max_retries)
            else:
                self._report(node, node.action, "failed")
                return Outcome("failed", node.index, f"{node.action[0]} failed {retries + 1} times: {step.message}",
                               steps)
