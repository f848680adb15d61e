"""A dependency-free text progress bar for long runs (the experiment, the bench)."""

import sys
import time


class ProgressBar:
    """Draws `label [#####.....]  42%  3.1 s` on a stream (stderr by default), redrawn in place on
    a terminal, a line per tenth elsewhere.

    Use as a context manager and pass `update` (a callable taking the fraction done, 0 to 1) to
    `run_experiment`; the line is finished on exit.
    """

    def __init__(self, label, width=40, stream=None):
        self.label = label
        self.width = width
        self.stream = stream if stream is not None else sys.stderr
        self.started = time.perf_counter()
        self.fraction = 0.0
        isatty = getattr(self.stream, "isatty", None)
        self.interactive = bool(isatty and isatty())

    def update(self, fraction):
        """Redraws the bar at `fraction` (clamped to [0, 1]). On a stream that is not a terminal
        (a log file, CI) it writes a line at every tenth instead of redrawing."""
        previous = self.fraction
        self.fraction = min(max(float(fraction), 0.0), 1.0)
        done = int(round(self.fraction * self.width))
        elapsed = time.perf_counter() - self.started
        line = (
            f"{self.label} [{'#' * done}{'.' * (self.width - done)}] "
            f"{self.fraction * 100:3.0f}%  {elapsed:.1f} s"
        )
        if self.interactive:
            self.stream.write("\r" + line)
        elif int(self.fraction * 10) > int(previous * 10) or fraction == 0.0:
            self.stream.write(line + "\n")
        else:
            return
        self.stream.flush()

    def __enter__(self):
        self.update(0.0)
        return self

    def __exit__(self, *exc):
        if self.interactive:
            self.stream.write("\n")
            self.stream.flush()
        return False
