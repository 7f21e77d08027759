"""Where the interactive game's frames go: one record per shown frame, and why ticks went unshown.

The loop (game.window_loop.GameApp) runs the simulation at a fixed 60 Hz and shows one frame after
each round of ticks. A tick that ran without a frame of its own is a *missed* tick; the game shows 60
fps exactly when no tick is missed. FrameLog records, for each shown frame, how long the loop
worked on it (input, ticks, render, present; a present that ran while the next frame was rendering
on the render thread counts only for the time it did not overlap) and how many ticks its frame
stands for, and puts
each missed tick on one of two accounts:

- *over budget*: the loop's own work on the frame before took longer than a tick (the renderer or
  the display was too slow for 60 fps there, or the machine stopped the process in the middle of
  that work: a frame's times cannot tell the two apart);
- *elsewhere*: the frame before was done in time, yet more than one tick passed. The process was
  not running when it wanted to (the machine gave the cores to something else, or stalled), or
  its sleep overslept.

`python -m game --frame-log FILE.csv` writes the records as the frames come and prints the summary
at exit.
"""

from __future__ import annotations

import csv
from array import array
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
    overlap_ms: float = 0.0   # of the present, the time the next frame's render ran beside it

    @property
    def work_ms(self) -> float:
        """The loop's time on this frame: its stages, less what ran beside the next render."""
        return self.poll_ms + self.tick_ms + self.render_ms + self.present_ms - self.overlap_ms


COLUMNS = tuple(f.name for f in fields(FrameRecord)) + ("work_ms",)


def _csv_row(r: FrameRecord) -> list:
    return [r.frame, r.tick, r.ticks, f"{r.at:.6f}", f"{r.poll_ms:.3f}", f"{r.tick_ms:.3f}",
            f"{r.render_ms:.3f}", f"{r.present_ms:.3f}", f"{r.overlap_ms:.3f}", f"{r.work_ms:.3f}"]


class FrameLog:
    """Frame records and their summary (see the module docstring). `dt`: the tick, seconds.

    `stream`: a text file the CSV goes to as the frames come (the header at once, then one row per
    frame), so that a long game neither fills memory nor loses its log if it ends badly. `keep`:
    how many records stay in `records` (None: all, 0: none). The summary covers every frame added
    either way: it keeps three float64 times per frame (24 bytes, 5 MB an hour at 60 fps)."""

    def __init__(self, dt: float, keep: int | None = None, stream=None):
        if not dt > 0.0:
            raise ValueError(f"dt must be positive, got {dt!r}")
        if keep is not None and keep < 0:
            raise ValueError(f"keep must be None or at least 0, got {keep!r}")
        self.dt_ms = dt * 1e3
        self.keep = keep
        self.records: list[FrameRecord] = []
        self.frames = 0
        self.missed_over_budget = 0
        self.missed_elsewhere = 0
        self.over_budget_frames = 0
        self._last_work_ms = None
        self._first_at = self._last_at = None
        self._ticks_after_first = 0
        self._times = {name: array("d") for name in ("render_ms", "present_ms", "work_ms")}
        self._writer = None
        self._stream = stream
        if stream is not None:
            self._writer = csv.writer(stream)
            self._writer.writerow(COLUMNS)

    def add(self, record: FrameRecord) -> None:
        missed = max(record.ticks - 1, 0)
        work_ms = record.work_ms
        if self._last_work_ms is not None and missed:
            if self._last_work_ms > self.dt_ms:
                self.missed_over_budget += missed
            else:
                self.missed_elsewhere += missed
        # the first frame's missed ticks (if any) have no frame before them: they are not counted
        if work_ms > self.dt_ms:
            self.over_budget_frames += 1
        self._last_work_ms = work_ms
        if self._first_at is None:
            self._first_at = record.at
        else:
            self._ticks_after_first += record.ticks
        self._last_at = record.at
        self.frames += 1
        self._times["render_ms"].append(record.render_ms)
        self._times["present_ms"].append(record.present_ms)
        self._times["work_ms"].append(work_ms)
        if self._writer is not None:
            self._writer.writerow(_csv_row(record))
        if self.keep is None or self.keep > 0:
            self.records.append(record)
            if self.keep is not None and len(self.records) > self.keep:
                del self.records[:len(self.records) - self.keep]

    def summary(self) -> dict:
        """Counts, rates, medians and p95 over every frame added."""
        out = {"frames": self.frames, "over_budget_frames": self.over_budget_frames,
               "missed_ticks_over_budget": self.missed_over_budget,
               "missed_ticks_elsewhere": self.missed_elsewhere}
        if self.frames >= 2:
            span = self._last_at - self._first_at
            ticks = self._ticks_after_first
            out["seconds"] = span
            out["fps"] = (self.frames - 1) / span if span > 0 else 0.0
            out["shown_share"] = (self.frames - 1) / ticks if ticks else 1.0
        for name, times in self._times.items():
            if len(times):
                values = np.frombuffer(times, np.float64)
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

    def flush(self) -> None:
        """Push the rows streamed so far to the file."""
        if self._stream is not None:
            self._stream.flush()

    def write_csv(self, path) -> None:
        """The records kept (`keep`), as CSV."""
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(COLUMNS)
            for r in self.records:
                w.writerow(_csv_row(r))
