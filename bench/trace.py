"""Chrome Trace Event output (`--trace FILE`): opens in Perfetto (ui.perfetto.dev) and chrome://tracing.

The file is a JSON object {"traceEvents": [...], "displayTimeUnit": "ms", "otherData": {...}}.
Each configuration (preset, size, thread count) is one process (pid 1, 2, ...; named by a
"process_name" metadata event) with one thread (tid 1, the render thread). Every measured frame
is a complete event ("ph": "X", ts and dur in microseconds) named "frame", holding one slice per
pass (shadow, main, hologram, bloom, composite), which hold the pipeline's stage slices (vertex,
setup, binning, raster, gather, fragment (interpolation included) > fragment:<program>, merge), which hold the
numba kernel calls (category "kernel"). Times start at each configuration's first measured frame.
"""
from __future__ import annotations

import json

from .profiler import FRAME, PASSES

PID_BASE = 1
RENDER_TID = 1


def run_label(run: dict) -> str:
    t = run.get("threads")
    threads = f"{t} thread{'s' if t != 1 else ''}" if t is not None else "threads ?"
    return f"{run['width']}x{run['height']}, {threads}, {run['preset']}"


def _category(name: str) -> str:
    if name == FRAME:
        return "frame"
    return "pass" if name in PASSES else "stage"


def trace_events(runs: list[dict]) -> list[dict]:
    """The trace events of every run that kept its trace (run['trace_frames'])."""
    events: list[dict] = []
    for i, run in enumerate(runs):
        pid = PID_BASE + i
        events.append({"name": "process_name", "ph": "M", "pid": pid, "tid": RENDER_TID, "ts": 0,
                       "args": {"name": run_label(run)}})
        events.append({"name": "thread_name", "ph": "M", "pid": pid, "tid": RENDER_TID, "ts": 0,
                       "args": {"name": "render"}})
        slices = []
        per_frame = run.get("per_frame") or []
        for k, fr in enumerate(run.get("trace_frames") or []):
            tick = per_frame[k]["world"]["tick"] if k < len(per_frame) else None
            for name, ts, dur in fr["trace"]:
                ev = {"name": name, "cat": _category(name), "ph": "X", "ts": round(ts, 3), "dur": round(dur, 3),
                      "pid": pid, "tid": RENDER_TID}
                if name == FRAME:
                    ev["args"] = {"frame": k, "tick": tick}
                slices.append(ev)
            for name, ts, dur in fr["kernel_trace"]:
                slices.append({"name": name, "cat": "kernel", "ph": "X", "ts": round(ts, 3), "dur": round(dur, 3),
                               "pid": pid, "tid": RENDER_TID})
        slices.sort(key=lambda e: (e["ts"], -e["dur"]))   # parents before the children they contain
        events.extend(slices)
    return events


def write_trace(path, runs: list[dict], meta: dict | None = None) -> int:
    """Write the trace file; returns the number of complete ("X") events."""
    events = trace_events(runs)
    doc = {"traceEvents": events, "displayTimeUnit": "ms", "otherData": meta or {}}
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f, separators=(",", ":"))
    return sum(1 for e in events if e["ph"] == "X")
