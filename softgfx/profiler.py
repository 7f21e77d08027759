"""Per-pass timers and work counters that a frame passes through; near-free when switched off.

    prof = Profiler()
    prof.begin_frame()
    with prof.section("shadow"):
        ...
    prof.count("triangles_submitted", n)
    prof.end_frame()
    prof.frames  # list of {"sections": {name: ms}, "counters": {name: int}}
"""
from __future__ import annotations

import time
from contextlib import contextmanager


class Profiler:
    def __init__(self, enabled: bool = True, keep_frames: int | None = None):
        self.enabled = enabled
        self.keep_frames = keep_frames
        self.frames: list[dict] = []
        self._sections: dict[str, float] = {}
        self._counters: dict[str, int] = {}
        self._trace: list[tuple[str, int, int]] = []
        self._stack: list[str] = []

    def begin_frame(self) -> None:
        self._sections, self._counters, self._trace = {}, {}, []

    def end_frame(self) -> dict:
        frame = {"sections": self._sections, "counters": self._counters, "trace": self._trace}
        if self.enabled:
            self.frames.append(frame)
            if self.keep_frames is not None and len(self.frames) > self.keep_frames:
                del self.frames[0]
        return frame

    @contextmanager
    def section(self, name: str):
        if not self.enabled:
            yield
            return
        t0 = time.perf_counter_ns()
        try:
            yield
        finally:
            t1 = time.perf_counter_ns()
            self._sections[name] = self._sections.get(name, 0.0) + (t1 - t0) / 1e6
            self._trace.append((name, t0, t1))

    def count(self, name: str, value: int) -> None:
        if self.enabled:
            self._counters[name] = self._counters.get(name, 0) + int(value)

    @property
    def last(self) -> dict:
        return self.frames[-1] if self.frames else {"sections": {}, "counters": {}, "trace": []}


class _NullSection:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


class NullProfiler(Profiler):
    """The profiler used when none is given: every call does (almost) nothing."""

    _null = _NullSection()

    def __init__(self):
        super().__init__(enabled=False)

    def section(self, name: str):  # type: ignore[override]
        return self._null

    def count(self, name: str, value: int) -> None:
        pass
