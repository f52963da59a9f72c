"""The sweep's progress line on stderr (runs done, running, failed; elapsed time and ETA) and its
durations (fmt_s)."""
import math
import sys
import time


def fmt_s(s: float) -> str:
    if s is None or not math.isfinite(s):
        return "?"
    s = int(round(s))
    if s >= 3600:
        return f"{s // 3600}h{(s % 3600) // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


class Progress:
    def __init__(self, total_runs, done_before, cost_left):
        self.t0 = time.time()
        self.total, self.done_before = total_runs, done_before
        self.cost_left0 = cost_left  # estimated CPU s of the runs to do
        self.cost_done = 0.0
        self.finished = self.failed = self.running = 0
        self.last = 0.0
        self.tty = sys.stderr.isatty()

    def eta(self, cost_left_now, workers):
        el = time.time() - self.t0
        if self.cost_done > 0 and el > 0:
            return cost_left_now * el / self.cost_done  # measured wall per estimated CPU s, this invocation
        return cost_left_now / max(1, workers)

    def show(self, cost_left_now, workers, force=False):
        now = time.time()
        if not force and now - self.last < (1.0 if self.tty else 30.0):
            return
        self.last = now
        line = (f"[sweep] {self.done_before + self.finished}/{self.total} runs done ({self.running} running, "
                f"{self.failed} failed) elapsed {fmt_s(now - self.t0)} ETA {fmt_s(self.eta(cost_left_now, workers))}")
        if self.tty:
            sys.stderr.write("\r" + line.ljust(100))
            if force:
                sys.stderr.write("\n")
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()
