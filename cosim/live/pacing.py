"""``--realtime FACTOR``: the run paced to wall time (simulated time = FACTOR x wall time).

A recorder-like object: the master calls ``capture(k)`` at every recorded step. It looks at
the clock only every CHECK_SECONDS of simulated time and sleeps until the wall clock
catches up, so the pacing error does not grow with the run (the target is absolute).
"""
from __future__ import annotations

import time

CHECK_SECONDS = 0.005   # simulated seconds between two looks at the clock


class Pacer:
    def __init__(self, step: float, every: int, factor: float = 1.0):
        if not factor > 0:
            raise ValueError("the realtime factor must be > 0")
        self._dt = step / factor            # wall seconds per base step
        self._stride = max(1, int(round(CHECK_SECONDS / step / every))) * every
        self._next = 0
        self._start: float | None = None
        self.started: float | None = None   # perf_counter() at the first paced step
        self.capture = self._capture

    def _capture(self, k: int) -> None:
        if k < self._next:
            return
        self._next = k + self._stride
        now = time.perf_counter()
        if self._start is None:
            self._start = now - k * self._dt
            self.started = now
            return
        wait = self._start + k * self._dt - now
        if wait > 0:
            time.sleep(wait)

    def finish(self) -> dict:
        return {}
