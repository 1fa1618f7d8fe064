"""A throttled one-line progress report of a run (stderr by default)."""
from __future__ import annotations

import math
import sys
import time
from collections import deque

def _fmt_duration(s):
    if not math.isfinite(s):
        return "--:--:--"
    s = int(round(max(s, 0.0)))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class ProgressReporter:
    """One-line progress on ``stream`` (stderr by default):

        t = 0.1234 / 0.5 s (24.7%) | dt 1.25e-05 s | 41.3 ms/step | ETA 0:12:31 | step 9876

    ms/step and the ETA come from the last ``window`` calls (moving average; the ETA uses simulated time
    per wall second, so it follows dt).  On a TTY the line is redrawn in place at most every
    ``tty_interval`` s; otherwise plain lines at most every ``log_interval`` s.  ``update`` always prints
    when ``force=True`` or t has reached t_end; ``close()`` prints the last state if it was not shown and
    ends the line.  ``clock`` is injectable for tests.
    """

    def __init__(self, t_end, stream=None, *, window=50, tty_interval=0.5, log_interval=5.0,
                 clock=time.monotonic, prefix=""):
        self.t_end = float(t_end)
        self.stream = stream if stream is not None else sys.stderr
        try:
            self.tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self.interval = tty_interval if self.tty else log_interval
        self.clock = clock
        self.prefix = prefix
        self.history = deque(maxlen=max(2, int(window)))   # (wall, step, t)
        self.last_print = -math.inf
        self.pending = None                                  # last state not yet shown
        self._width = 0

    def stats(self):
        """(ms per step, simulated seconds per wall second) over the window; NaN until two calls."""
        if len(self.history) < 2:
            return math.nan, math.nan
        (w0, s0, t0), (w1, s1, t1) = self.history[0], self.history[-1]
        dw = w1 - w0
        ms = 1e3 * dw / (s1 - s0) if s1 > s0 else math.nan
        rate = (t1 - t0) / dw if dw > 0 else math.nan
        return ms, rate

    def format(self, step, t, dt):
        ms, rate = self.stats()
        remaining = max(self.t_end - t, 0.0)
        eta = remaining / rate if rate > 0 else (0.0 if remaining == 0 else math.nan)
        pct = 100.0 * t / self.t_end if self.t_end > 0 else 100.0
        ms_txt = f"{ms:.1f}" if math.isfinite(ms) else "--"
        return (f"{self.prefix}t = {t:.6g} / {self.t_end:.6g} s ({pct:.1f}%) | dt {dt:.3g} s | "
                f"{ms_txt} ms/step | ETA {_fmt_duration(eta)} | step {step}")

    def update(self, step, t, dt, force=False):
        now = self.clock()
        self.history.append((now, int(step), float(t)))
        self.pending = (int(step), float(t), float(dt))
        if force or t >= self.t_end or now - self.last_print >= self.interval:
            self._emit(now)

    def close(self):
        if self.pending is not None:
            self._emit(self.clock())
        if self.tty and self._width:
            self.stream.write("\n")
            self.stream.flush()
        self._width = 0

    def _emit(self, now):
        line = self.format(*self.pending)
        if self.tty:
            self.stream.write("\r" + line.ljust(self._width))
            self._width = len(line)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
        self.last_print = now
        self.pending = None
