"""A small text progress bar on stderr, with the rate and the time left.

It shows itself only when the work lasts longer than ``delay`` seconds and stderr is a
terminal (or when forced), so quick runs and logs stay clean.
"""

from __future__ import annotations

import sys
import time

#: Whether bars draw when a caller does not say (None: only on a terminal). The command line
#: sets it from ``--no-progress``.
DEFAULT_ENABLED: bool | None = None


class Progress:
    """Report progress of ``total`` steps of work.

    Parameters
    ----------
    total : int
        Number of steps.
    label : str
        What is being done, shown before the bar.
    stream : file, optional
        Where to draw (stderr by default).
    delay : float
        Seconds of work before the bar first appears [s].
    enabled : bool or None
        Force the bar on or off; None draws only on a terminal.
    """

    def __init__(self, total, label="", stream=None, delay=1.0, enabled=None):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.delay = delay
        if enabled is None:
            enabled = DEFAULT_ENABLED
        if enabled is None:
            enabled = getattr(self.stream, "isatty", lambda: False)()
        self.enabled = enabled
        self.done = 0
        self._start = time.perf_counter()
        self._last = 0.0
        self._drawn = False

    def update(self, steps: int = 1) -> None:
        """Count ``steps`` more steps done and redraw at most ten times a second.

        Parameters
        ----------
        steps : int
            Steps completed since the last call (default 1); the count stops at ``total``.
        """
        self.done = min(self.done + steps, self.total)
        now = time.perf_counter()
        if not self.enabled or now - self._start < self.delay:
            return
        if now - self._last < 0.1 and self.done < self.total:
            return
        self._last = now
        self._draw(now)

    def _draw(self, now):
        elapsed = now - self._start
        rate = self.done / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        width = 30
        filled = int(width * self.done / self.total)
        bar = "#" * filled + "-" * (width - filled)
        eta = _clock(left) if left != float("inf") else "--:--"
        self.stream.write(
            f"\r{self.label} [{bar}] {self.done}/{self.total} {rate:.1f}/s, {eta} left "
        )
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        """Finish the line if a bar was drawn."""
        if self._drawn:
            self._draw(time.perf_counter())
            self.stream.write("\n")
            self.stream.flush()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _clock(seconds: float) -> str:
    seconds = round(seconds)
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"
