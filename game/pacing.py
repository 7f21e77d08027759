"""The window's pace: how many fixed 60 Hz ticks are due at each frame, and rates over time.

The simulation runs at a fixed 60 Hz (game.sim.DT) whatever the frame rate. When frames are slow
the ticks catch up, at most MAX_CATCH_UP_STEPS per frame; a larger backlog is dropped (the game
slows down for a moment instead of freezing while it catches up), and counted.
"""

from __future__ import annotations

import time
from collections import deque

from game.sim import DT

MAX_CATCH_UP_STEPS = 8
"""At most this many simulation ticks per frame; a larger backlog is dropped."""


class FixedStepScheduler:
    """How many fixed ticks of `dt` are due at each frame, against a clock (seconds, float).

    Tick k (k = 1, 2, ...) is due at origin + k * dt. steps_due() returns the ticks due since
    the last call, at most max_steps; when more are due, the backlog is dropped (counted in
    `dropped`) and the schedule restarts from now. pause()/resume() stop and restart the
    schedule without a burst of catch-up ticks afterwards.
    """

    def __init__(self, dt: float = DT, max_steps: int = MAX_CATCH_UP_STEPS,
                 clock=time.perf_counter):
        if not dt > 0.0:
            raise ValueError(f"dt must be positive, got {dt!r}")
        if max_steps < 1:
            raise ValueError(f"max_steps must be at least 1, got {max_steps!r}")
        self.dt = float(dt)
        self.max_steps = int(max_steps)
        self.clock = clock
        self.ticks = 0                           # ticks handed out since the origin
        self.dropped = 0                         # ticks dropped in total
        self._origin = clock()
        self._paused = False

    def steps_due(self) -> int:
        if self._paused:
            return 0
        now = self.clock()
        # ticks due by now: the largest k with origin + k * dt <= now (the same expression as in
        # time_until_next, so the two never disagree about float rounding)
        k = int((now - self._origin) / self.dt)
        while self._origin + (k + 1) * self.dt <= now:
            k += 1
        while k > 0 and self._origin + k * self.dt > now:
            k -= 1
        due = k - self.ticks
        if due <= 0:
            return 0
        if due > self.max_steps:
            self.dropped += due - self.max_steps
            due = self.max_steps
            self.ticks += due
            self._origin = now - self.ticks * self.dt     # the next tick is due one dt from now
            return due
        self.ticks += due
        return due

    def time_until_next(self) -> float:
        """Seconds until the next tick is due (0 if it already is; dt while paused)."""
        if self._paused:
            return self.dt
        wait = self._origin + (self.ticks + 1) * self.dt - self.clock()
        return wait if wait > 0.0 else 0.0

    @property
    def paused(self) -> bool:
        return self._paused

    def pause(self) -> None:
        self._paused = True

    def resume(self) -> None:
        if self._paused:
            self._paused = False
            self.restart()

    def restart(self) -> None:
        """Start the schedule afresh from now: time until now is neither caught up nor
        counted as dropped (after the first frame, which may wait for the JIT)."""
        self._origin = self.clock() - self.ticks * self.dt


class RateMeter:
    """Events per second over the last `window` seconds (frame rate, tick rate)."""

    def __init__(self, window: float = 1.0):
        self.window = window
        self._times: deque = deque()
        self._counts: deque = deque()
        self._total = 0

    def add(self, now: float, count: int = 1) -> None:
        self._times.append(now)
        self._counts.append(count)
        self._total += count
        while self._times and self._times[0] < now - self.window:
            self._times.popleft()
            self._total -= self._counts.popleft()

    def rate(self, now: float) -> float:
        while self._times and self._times[0] < now - self.window:
            self._times.popleft()
            self._total -= self._counts.popleft()
        if not self._times:
            return 0.0
        span = max(now - self._times[0], self.window * 0.5)
        return self._total / span
