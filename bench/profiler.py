"""PassProfiler: softgfx's Profiler, plus the work counters of each pass and of each program.

GameRenderer times its passes with `profiler.section(pass name)` and the pipeline counts its work
with `profiler.count(...)` for the whole frame. This subclass also keeps, per frame:

    pass_counters   {pass: {counter: value}}: each counter's growth inside that pass's section
    shaded          {pass: {"<program>/deferred" or "<program>/forward": fragments shaded}}
    batches         {pass: number of deferred (visibility-buffer) batches that shaded pixels}

Attribution of shaded fragments to a program reads the pipeline's stage order (softgfx.pipeline):
a draw's `pixels_shaded` count follows its "fragment:<program>" section, and a deferred batch
runs its "gather" stage after "raster" while a forward draw goes straight from "raster" to its
fragments. These figures only feed the byte estimate (bench.traffic); the timings do not use them.
"""
from __future__ import annotations

import time

from softgfx.profiler import Profiler

PASSES = ("shadow", "prepare", "main", "hologram", "bloom", "composite")
FRAME = "frame"


class PassProfiler(Profiler):
    def __init__(self, keep_frames: int | None = 4):
        super().__init__(enabled=True, keep_frames=keep_frames)
        self._reset_pass_state()

    def _reset_pass_state(self) -> None:
        self._pass_counters: dict[str, dict[str, int]] = {}
        self._shaded: dict[str, dict[str, int]] = {}
        self._batches: dict[str, int] = {}
        self._pass: str | None = None
        self._program: str | None = None
        self._deferred = False

    def begin_frame(self) -> None:
        super().begin_frame()
        self._reset_pass_state()

    def end_frame(self) -> dict:
        frame = super().end_frame()
        frame["pass_counters"] = self._pass_counters
        frame["shaded"] = self._shaded
        frame["batches"] = self._batches
        return frame

    def section(self, name: str):
        return _PassSection(self, name)

    def count(self, name: str, value: int) -> None:
        super().count(name, value)
        if name == "pixels_shaded":
            key = f"{self._program or '?'}/{'deferred' if self._deferred else 'forward'}"
            per_pass = self._shaded.setdefault(self._pass or "?", {})
            per_pass[key] = per_pass.get(key, 0) + int(value)
            self._program = None


class _PassSection:
    """A timed section that also attributes the work counters to passes and programs."""

    __slots__ = ("prof", "name", "is_pass", "before", "outer", "t0")

    def __init__(self, prof: PassProfiler, name: str):
        self.prof, self.name = prof, name

    def __enter__(self):
        prof, name = self.prof, self.name
        self.is_pass = name in PASSES
        if self.is_pass:
            self.before = dict(prof._counters)
            self.outer, prof._pass = prof._pass, name
        self.t0 = time.perf_counter_ns()
        return None

    def __exit__(self, *exc):
        prof, name = self.prof, self.name
        prof._add(name, self.t0, time.perf_counter_ns())
        if name == "raster":
            prof._deferred = False
        elif name == "gather":
            prof._deferred = True
            if prof._pass is not None:
                prof._batches[prof._pass] = prof._batches.get(prof._pass, 0) + 1
        elif name.startswith("fragment:"):
            prof._program = name[len("fragment:"):]
        if self.is_pass:
            prof._pass = self.outer
            before = self.before
            counters = prof._pass_counters.setdefault(name, {})   # (a pass may run in several pieces)
            for k, v in prof._counters.items():
                counters[k] = counters.get(k, 0) + v - before.get(k, 0)
        return False
