"""Waiting for a real robot: a task starts only once every input it needs is there (TF, the
move_base server, camera topics, services), and, when asked to, once someone says start.  The
wait reports what is still missing every few seconds and is bounded.

Pure logic with the clock, the sleep and the report passed in, so it is tested without ROS; the
checks themselves (ros/robot_inputs.py) ask ROS."""
from dataclasses import dataclass
from typing import Callable, List


@dataclass
class Requirement:
    name: str  # what a person reads: "TF map -> base_footprint", "move_base action server /move_base"
    present: Callable[[], bool]


@dataclass
class WaitResult:
    ready: bool
    message: str
    waited: float


class ReadinessWait:
    """wait() returns when every requirement is present (and start() was called, when
    `wait_for_start`), or fails after `timeout` seconds (0: no bound) with what was missing."""

    def __init__(self, requirements: List[Requirement], timeout=120.0, report_every=5.0, wait_for_start=False,
                 now: Callable[[], float] = None, sleep: Callable[[float], None] = None,
                 report: Callable[[str], None] = print, stopped: Callable[[], bool] = lambda: False):
        if timeout < 0 or report_every <= 0:
            raise ValueError(f"readiness wait needs timeout >= 0 and report_every > 0, got {timeout}, {report_every}")
        self.requirements = list(requirements)
        self.timeout, self.report_every, self.wait_for_start = timeout, report_every, wait_for_start
        self.now, self.sleep, self.report, self.stopped = now, sleep, report, stopped
        self.start_requested = False

    def start(self):
        """The operator's go (the ~start service)."""
        self.start_requested = True

    def missing(self):
        return [r.name for r in self.requirements if not r.present()]

    def _blocking(self, missing):
        what = list(missing)
        if self.wait_for_start and not self.start_requested:
            what.append("the start call (~start)")
        return what

    def wait(self, poll=0.2) -> WaitResult:
        begin = self.now()
        next_report = begin
        while True:
            waiting_for = self._blocking(self.missing())
            elapsed = self.now() - begin
            if not waiting_for:
                return WaitResult(True, f"all inputs present after {elapsed:.1f} s", elapsed)
            if self.stopped():
                return WaitResult(False, f"stopped while waiting for: {', '.join(waiting_for)}", elapsed)
            if self.timeout and elapsed >= self.timeout:
                return WaitResult(False, f"gave up after {self.timeout:.0f} s waiting for: {', '.join(waiting_for)}",
                                  elapsed)
            if self.now() >= next_report:
                bound = f" (giving up at {self.timeout:.0f} s)" if self.timeout else ""
                self.report(f"waiting {elapsed:.0f} s for: {', '.join(waiting_for)}{bound}")
                next_report = self.now() + self.report_every
            self.sleep(poll)

