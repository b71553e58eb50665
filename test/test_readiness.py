"""The real-robot wait: starts when every input is there (and the start call came, when asked),
reports what is missing every few seconds, and gives up after its bound."""
import pytest

from semantic_map_navigation.readiness import ReadinessWait, Requirement


class FakeClock:
    def __init__(self):
        self.t = 0.0
        self.events = {}  # time -> callable run once the clock passes it

    def now(self):
        return self.t

    def sleep(self, seconds):
        self.t += seconds
        for when in sorted(list(self.events)):
            if when <= self.t:
                self.events.pop(when)()


def make(clock, present, **kwargs):
    reports = []
    requirements = [Requirement(name, lambda name=name: present[name]) for name in present]
    wait = ReadinessWait(requirements, now=clock.now, sleep=clock.sleep, report=reports.append, **kwargs)
    return wait, reports


def test_starts_once_the_last_input_appears_and_reports_what_is_missing():
    clock, present = FakeClock(), {"TF map -> base_footprint": False, "action server /move_base": False}
    clock.events[3.0] = lambda: present.update({"TF map -> base_footprint": True})
    clock.events[11.0] = lambda: present.update({"action server /move_base": True})
    wait, reports = make(clock, present, timeout=60.0, report_every=5.0)
    result = wait.wait(poll=0.5)
    assert result.ready and 11.0 <= result.waited < 11.6
    assert reports[0] == ("waiting 0 s for: TF map -> base_footprint, action server /move_base "
                          "(giving up at 60 s)")
    assert reports[-1].startswith("waiting 10 s for: action server /move_base")
    assert len(reports) == 3  # at 0, 5 and 10 s


def test_gives_up_after_its_bound_naming_what_never_came():
    clock, present = FakeClock(), {"topic /kinect_head/rgb/image_rect_color": False, "service /robot/manipulate": True}
    wait, _ = make(clock, present, timeout=8.0)
    result = wait.wait(poll=1.0)
    assert not result.ready
    assert result.message == "gave up after 8 s waiting for: topic /kinect_head/rgb/image_rect_color"


def test_waits_for_the_start_call_when_asked_and_without_bound_when_zero():
    clock, present = FakeClock(), {"TF map -> base_footprint": True}
    wait, reports = make(clock, present, timeout=0.0, report_every=30.0, wait_for_start=True)
    clock.events[95.0] = wait.start
    result = wait.wait(poll=1.0)
    assert result.ready and result.waited >= 95.0
    assert reports[0] == "waiting 0 s for: the start call (~start)"


def test_a_shutdown_ends_the_wait_and_bad_bounds_are_refused():
    clock = FakeClock()
    wait = ReadinessWait([Requirement("x", lambda: False)], now=clock.now, sleep=clock.sleep, report=lambda _: None,
                         stopped=lambda: clock.t > 2.0)
    assert wait.wait().message.startswith("stopped while waiting for: x")
    with pytest.raises(ValueError):
        ReadinessWait([], timeout=-1.0)
