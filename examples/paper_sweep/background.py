"""Gives the calling process (and the runs it starts) only the CPU time nobody else wants.

On Linux with scheduler autogroups (/proc/sys/kernel/sched_autogroup_enabled = 1, Debian's
default) each session started with setsid is a group of its own, and
groups share the cores equally whatever their processes' nice value or SCHED_IDLE policy: three
SCHED_IDLE studies in their own sessions left a compile 5.3 min of CPU in 11.5 min of wall time
on 2 cores. So both are set: the session's autogroup to nice 19 (the group's weight) and the
process to SCHED_IDLE (its weight within the group); the runs it starts inherit both. The
autogroup is changed only when this process leads its session (started with setsid): in a
terminal's session it would slow everything else started from that terminal too.
"""
import os
import time


def yield_to_foreground():
    """Best effort: returns what could be set, e.g. ['SCHED_IDLE', 'autogroup nice 19']."""
    done = []
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
        done.append("SCHED_IDLE")
    except (AttributeError, OSError):
        pass
    if os.getsid(0) != os.getpid():
        return done
    for attempt in range(3):  # the kernel takes one unprivileged autogroup change per 100 ms (EAGAIN)
        try:
            with open("/proc/self/autogroup", "w") as f:
                f.write("19")
            done.append("autogroup nice 19")
            break
        except BlockingIOError:
            time.sleep(0.15)
        except OSError:
            break
    return done
