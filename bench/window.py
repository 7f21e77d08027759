"""`--window SECONDS`: the game itself, in a real window at its default settings, on the flight.

The autopilot's benchmark flight (game.flight.fly, seed 7) is written as a replay of SECONDS x 60
ticks, and `python -m game --replay FILE --exit-at-end --frame-log FILE.csv` plays it in a
subprocess: the window, the 60 Hz loop, the render thread and the display's present, exactly as a
player's game runs (default internal size, window size and quality). The frame log says how many
of the ticks got a frame of their own (60 fps is all of them) and where the time went.

It needs a display: under no display, run it inside a virtual one (`xvfb-run -a python -m bench
--window 30`).
"""
from __future__ import annotations

import csv
import os
import subprocess
import sys
import tempfile
from dataclasses import fields

TICKS_PER_SECOND = 60
START_TIMEOUT = 900.0
"""Seconds the game may take beyond the replay's length: a first run compiles the kernels."""


def display_available() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def write_flight_replay(path, seconds: float, seed: int | None = None) -> int:
    """The benchmark flight's first `seconds` of autopilot input as a replay file; returns ticks."""
    from game.flight import FLIGHT_SEED
    from game.replay import ReplayWriter
    from game.sim import Autopilot, World
    seed = FLIGHT_SEED if seed is None else int(seed)
    ticks = max(1, int(round(seconds * TICKS_PER_SECOND)))
    world, pilot = World(seed, endless=True), Autopilot(seed)
    with ReplayWriter(path, seed, endless=True) as writer:
        for _ in range(ticks):
            tick_input = pilot.decide(world)
            writer.record(tick_input)
            world.step(tick_input)
    return ticks


def read_frame_log(path):
    """The FrameRecords of a --frame-log CSV."""
    from game.frame_log import FrameRecord
    kinds = {f.name: f.type for f in fields(FrameRecord)}
    records = []
    with open(path, newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            records.append(FrameRecord(**{name: (int(row[name]) if kinds[name] in ("int", int)
                                                 else float(row[name]))
                                          for name in kinds if name in row}))
    return records


def summarize(records, ticks: int) -> dict:
    """The window's figures from its frame records (game.frame_log.FrameLog's summary, plus how
    many of the replay's ticks were shown)."""
    from game.frame_log import FrameLog
    from game.sim import DT

    from .stats import summarize as summarize_series
    log = FrameLog(DT, keep=0)
    for r in records:
        log.add(r)
    out = log.summary()
    out["ticks"] = int(ticks)
    out["ticks_shown"] = len({r.tick for r in records})
    out["overlap_ms"] = summarize_series([r.overlap_ms for r in records])["median"]
    return out


def measure_window(seconds: float, seed: int | None = None, extra_args=(), env=None,
                   runner=subprocess.run) -> dict:
    """Play the flight's replay in a window (see the module docstring); the summary dict.

    Raises RuntimeError with the game's own last lines when it fails."""
    with tempfile.TemporaryDirectory(prefix="softgfx-window-") as tmp:
        replay = os.path.join(tmp, "flight.rec")
        frame_log = os.path.join(tmp, "frames.csv")
        ticks = write_flight_replay(replay, seconds, seed)
        command = [sys.executable, "-m", "game", "--replay", replay, "--exit-at-end",
                   "--frame-log", frame_log, *extra_args]
        done = runner(command, capture_output=True, text=True, env=env,
                      timeout=seconds + START_TIMEOUT)
        if done.returncode != 0 or not os.path.exists(frame_log):
            tail = " | ".join((done.stderr or "").strip().splitlines()[-3:])
            raise RuntimeError(f"the game exited with status {done.returncode}: {tail}")
        summary = summarize(read_frame_log(frame_log), ticks)
    summary["seconds_asked"] = float(seconds)
    summary["command"] = ["python", "-m", "game", "--replay", "FLIGHT", "--exit-at-end",
                          "--frame-log", "FILE.csv", *extra_args]
    return summary
