"""A minimal progress bar on stderr, shown only on a terminal."""

from __future__ import annotations

import sys
import time


class Progress:
    """Context manager; call `update(fraction)` with 0..1."""

    def __init__(self, label: str, *, enabled: bool = True, stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = enabled and self.stream.isatty()
        self._t0 = time.perf_counter()
        self._last = -1

    def __enter__(self) -> "Progress":
        self._t0 = time.perf_counter()
        return self

    def update(self, fraction: float) -> None:
        if not self.enabled:
            return
        pct = int(100 * min(max(fraction, 0.0), 1.0))
        if pct == self._last:
            return
        self._last = pct
        filled = pct * 30 // 100
        elapsed = time.perf_counter() - self._t0
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] {pct:3d}% "
                          f"{elapsed:6.1f} s")
        self.stream.flush()

    def __exit__(self, kind, *exc) -> None:
        # a bar never drawn (the work it would show did not run) stays unwritten
        if self.enabled and self._last >= 0:
            if kind is None:  # an error or an interrupt leaves the bar where it stopped
                self.update(1.0)
            self.stream.write("\n")
            self.stream.flush()
