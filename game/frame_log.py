"""Where the interactive game's frames go: one record per shown frame, and why ticks went unshown.

The loop (game.app.GameApp) runs the simulation at a fixed 60 Hz and shows one frame after each
round of ticks. A tick that ran without a frame of its own is a *missed* tick; the game shows 60
fps exactly when no tick is missed. FrameLog records, for each shown frame, how long the loop
worked on it (input, ticks, render, present) and how many ticks its frame stands for, and puts
each missed tick on one of two accounts:

- *over budget*: the loop's own work on the frame before took longer than a tick (the renderer or
  the display was too slow for 60 fps there, or the machine stopped the process in the middle of
  that work: a frame's times cannot tell the two apart);
- *elsewhere*: the frame before was done in time, yet more than one tick passed. The process was
  not running when it wanted to (the machine gave the cores to something else, or stalled), or
  its sleep overslept.

`python -m game --frame-log FILE.csv` writes the records and prints the summary at exit.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class FrameRecord:
    """One shown frame; times in ms, `at` in seconds since the loop started."""

    frame: int           # 1, 2, ... in the order shown
    tick: int            # the world's tick shown
    ticks: int           # ticks run for this frame (1 when none was missed)
    at: float            # when it was shown
    poll_ms: float
    tick_ms: float       # the world's steps
    render_ms: float
    present_ms: float

    @property
    def work_ms(self) -> float:
        return self.poll_ms + self.tick_ms + self.render_ms + self.present_ms


COLUMNS = tuple(f.name for f in fields(FrameRecord)) + ("work_ms",)


class FrameLog:
    """Frame records and their summary (see the module docstring). `dt`: the tick, seconds."""

    def __init__(self, dt: float, keep: int | None = None):
        if not dt > 0.0:
            raise ValueError(f"dt must be positive, got {dt!r}")
        self.dt_ms = dt * 1e3
        self.keep = keep                  # None: every record; n: the last n (the summary counts all)
        self.records: list[FrameRecord] = []
        self.frames = 0
        self.missed_over_budget = 0
        self.missed_elsewhere = 0
        self.over_budget_frames = 0
        self._last_work_ms = None

    def add(self, record: FrameRecord) -> None:
        missed = max(record.ticks - 1, 0)
        if self._last_work_ms is not None and missed:
            if self._last_work_ms > self.dt_ms:
                self.missed_over_budget += missed
            else:
                self.missed_elsewhere += missed
        # the first frame's missed ticks (if any) have no frame before them: they are not counted
        if record.work_ms > self.dt_ms:
            self.over_budget_frames += 1
        self._last_work_ms = record.work_ms
        self.frames += 1
        self.records.append(record)
        if self.keep is not None and len(self.records) > self.keep:
            del self.records[:len(self.records) - self.keep]

    def summary(self) -> dict:
        """Counts over every frame added; medians and p95 over the records kept."""
        out = {"frames": self.frames, "over_budget_frames": self.over_budget_frames,
               "missed_ticks_over_budget": self.missed_over_budget,
               "missed_ticks_elsewhere": self.missed_elsewhere}
        if len(self.records) >= 2:
            span = self.records[-1].at - self.records[0].at
            ticks = sum(r.ticks for r in self.records[1:])
            out["seconds"] = span
            out["fps"] = (len(self.records) - 1) / span if span > 0 else 0.0
            out["shown_share"] = (len(self.records) - 1) / ticks if ticks else 1.0
        for name in ("render_ms", "present_ms", "work_ms"):
            values = np.array([getattr(r, name) for r in self.records], np.float64)
            if values.size:
                out[name] = {"median": float(np.median(values)), "p95": float(np.percentile(values, 95))}
        return out

    def summary_line(self) -> str:
        s = self.summary()
        if "fps" not in s:
            return f"frame log: {s['frames']} frame(s) shown"
        return (f"frame log: {s['frames']} frames in {s['seconds']:.1f} s ({s['fps']:.1f} fps); "
                f"work per frame {s['work_ms']['median']:.1f} ms median, {s['work_ms']['p95']:.1f} ms p95 "
                f"(render {s['render_ms']['median']:.1f}, present {s['present_ms']['median']:.1f}); "
                f"{s['over_budget_frames']} frame(s) over the {self.dt_ms:.1f} ms tick; ticks not shown: "
                f"{s['missed_ticks_over_budget']} after a frame over budget, "
                f"{s['missed_ticks_elsewhere']} while the process was not running or overslept")

    def write_csv(self, path) -> None:
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(COLUMNS)
            for r in self.records:
                w.writerow([r.frame, r.tick, r.ticks, f"{r.at:.6f}", f"{r.poll_ms:.3f}", f"{r.tick_ms:.3f}",
                            f"{r.render_ms:.3f}", f"{r.present_ms:.3f}", f"{r.work_ms:.3f}"])
