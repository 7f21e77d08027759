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

from contextlib import contextmanager

from softgfx.profiler import Profiler

PASSES = ("shadow", "main", "hologram", "bloom", "composite")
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

    @contextmanager
    def section(self, name: str):
        is_pass = name in PASSES
        if is_pass:
            before = dict(self._counters)
            outer, self._pass = self._pass, name
        try:
            with super().section(name):
                yield
        finally:
            if name == "raster":
                self._deferred = False
            elif name == "gather":
                self._deferred = True
                if self._pass is not None:
                    self._batches[self._pass] = self._batches.get(self._pass, 0) + 1
            elif name.startswith("fragment:"):
                self._program = name[len("fragment:"):]
            if is_pass:
                self._pass = outer
                delta = {k: v - before.get(k, 0) for k, v in self._counters.items()}
                self._pass_counters[name] = delta

    def count(self, name: str, value: int) -> None:
        super().count(name, value)
        if name == "pixels_shaded":
            key = f"{self._program or '?'}/{'deferred' if self._deferred else 'forward'}"
            per_pass = self._shaded.setdefault(self._pass or "?", {})
            per_pass[key] = per_pass.get(key, 0) + int(value)
            self._program = None
