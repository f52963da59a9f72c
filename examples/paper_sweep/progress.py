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
    """ETA: the runs left, by the cost model, times the wall time the finished runs took per
    estimated CPU second (their summaries' wall_time_s: the grid's whole history, not this
    invocation's first minutes), over the workers."""

    def __init__(self, total_runs, done_before, cost_left, measured=(0.0, 0.0)):
        self.t0 = time.time()
        self.total, self.done_before = total_runs, done_before
        self.cost_left0 = cost_left  # estimated CPU s of the runs to do
        self.wall_measured, self.cost_measured = measured  # finished runs: wall s, estimated CPU s
        self.finished = self.failed = self.running = 0
        self.last = 0.0
        self.tty = sys.stderr.isatty()

    def measured(self, wall_s, est_cpu_s):
        """A run finished in wall_s (its summary's wall time) against est_cpu_s by the cost model."""
        if wall_s and wall_s > 0 and est_cpu_s > 0:
            self.wall_measured += wall_s
            self.cost_measured += est_cpu_s

    def eta(self, cost_left_now, workers):
        ratio = self.wall_measured / self.cost_measured if self.cost_measured > 0 else 1.0
        return cost_left_now * ratio / max(1, workers)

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


def measured_cost(pairs):
    """(sum of wall s, sum of estimated CPU s) over (wall_s, est_cpu_s) pairs with both positive."""
    ok = [(w, e) for w, e in pairs if w and w > 0 and e > 0]
    return sum(w for w, _ in ok), sum(e for _, e in ok)
