"""A node's account of its inputs: messages received per topic, frames processed, frames dropped by
reason, the last error, and when a drop is worth a warning (the first of its kind, then at most one
every `warn_every` seconds with the count since).  Pure bookkeeping, shared by every node through
ros/input_health.py, which logs the warnings and publishes the tally on /diagnostics."""
from collections import Counter
from dataclasses import dataclass, field


@dataclass
class _WarnState:
    last_warned: float
    suppressed: int = 0


@dataclass
class InputTally:
    warn_every: float = 10.0
    received: Counter = field(default_factory=Counter)
    dropped: Counter = field(default_factory=Counter)  # reason -> frames
    events: Counter = field(default_factory=Counter)  # what else a node counts (e.g. detections rejected, by reason)
    processed: int = 0
    last_error: str = ""
    last_error_time: float = float("-inf")
    _warned: dict = field(default_factory=dict)  # (topic, reason) -> _WarnState
    _rate_marks: dict = field(default_factory=dict)  # topic -> (time, count) at the last rate reading

    def receive(self, topic):
        self.received[topic] += 1

    def process(self):
        self.processed += 1

    def count(self, event, times=1):
        self.events[event] += times

    def drop(self, topic, reason, detail, now):
        """Count a dropped frame; returns the warning to log now, or None while it is throttled."""
        self.dropped[reason] += 1
        self.last_error = f"{topic}: {detail}"
        self.last_error_time = now
        key = (topic, reason)
        state = self._warned.get(key)
        if state is None:
            self._warned[key] = _WarnState(now)
            return f"{topic}: {detail}; message dropped"
        if now - state.last_warned < self.warn_every:
            state.suppressed += 1
            return None
        text = f"{topic}: {detail}; message dropped ({state.suppressed + 1} such since the last warning)"
        self._warned[key] = _WarnState(now)
        return text

    def rates(self, now):
        """Messages a second per topic since the previous call (0 on the first call for a topic)."""
        out = {}
        for topic, count in self.received.items():
            then, before = self._rate_marks.get(topic, (now, count))
            out[topic] = (count - before) / (now - then) if now > then else 0.0
            self._rate_marks[topic] = (now, count)
        return out

    def recently_failed(self, now, window):
        return now - self.last_error_time < window

    def values(self, now):
        """(key, value) rows for a diagnostic status, rates first."""
        rows = [(f"{topic} rate (Hz)", f"{rate:.2f}") for topic, rate in sorted(self.rates(now).items())]
        rows += [(f"{topic} received", str(count)) for topic, count in sorted(self.received.items())]
        rows.append(("frames processed", str(self.processed)))
        rows += [(f"dropped: {reason}", str(count)) for reason, count in sorted(self.dropped.items())]
        rows += [(event, str(count)) for event, count in sorted(self.events.items())]
        rows.append(("last error", self.last_error or "none"))
        return rows
