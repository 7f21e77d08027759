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

    def section(self, name: str):
        """A context manager timing its block under `name` (nested sections are timed too)."""
        if not self.enabled:
            return _NULL_SECTION
        return _Section(self, name)

    def _add(self, name: str, t0: int, t1: int) -> None:
        self._sections[name] = self._sections.get(name, 0.0) + (t1 - t0) / 1e6
        self._trace.append((name, t0, t1))

    def count(self, name: str, value: int) -> None:
        if self.enabled:
            self._counters[name] = self._counters.get(name, 0) + int(value)

    @property
    def last(self) -> dict:
        return self.frames[-1] if self.frames else {"sections": {}, "counters": {}, "trace": []}


class _NullSection:
    __slots__ = ()

    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


class _Section:
    """One timed block (a plain class: a generator-based context manager costs several times more)."""

    __slots__ = ("prof", "name", "t0")

    def __init__(self, prof: Profiler, name: str):
        self.prof, self.name = prof, name

    def __enter__(self):
        self.t0 = time.perf_counter_ns()
        return None

    def __exit__(self, *exc):
        t1 = time.perf_counter_ns()
        prof, name, t0 = self.prof, self.name, self.t0
        sections = prof._sections
        sections[name] = sections.get(name, 0.0) + (t1 - t0) / 1e6   # (Profiler._add, inlined: ~110 a frame)
        prof._trace.append((name, t0, t1))
        return False


_NULL_SECTION = _NullSection()


class NullProfiler(Profiler):
    """The profiler used when none is given: every call does (almost) nothing."""

    def __init__(self):
        super().__init__(enabled=False)

    def section(self, name: str):  # type: ignore[override]
        return _NULL_SECTION

    def count(self, name: str, value: int) -> None:
        pass
