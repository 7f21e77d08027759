"""How the frame time scales with the thread count: speed-ups against 1 thread, and their ceiling.

The Python side of a frame (draw calls, uniforms, numpy glue) runs on one thread whatever the thread
count, so only the time inside numba kernels can shrink. With s the Python-side share of the
1-thread frame, no run on t threads can be faster than 1 / (s + (1 - s) / t) times the 1-thread run
(Amdahl's law), however well the kernels scale: that ceiling is reported next to the measured
speed-ups, so that a poor speed-up can be told apart from a large serial share.

Nor need the machine: on a virtual machine the second core may be shared with a neighbour. Each
entry also gives the speed-up of references timed beside the frames: the 8-bit conversion alone
(memory-bound) and bench.reference's two register-only kernels. The latency-bound one is what the
cores gave during the run; the throughput-bound one is the ceiling for work that keeps a core's
units busy, as the renderer's kernels do: on two hardware threads of one core (SMT) it stays well
below 2x while the latency-bound one reaches it. The renderer's speed-up is to be read against
them.

The kernels themselves need not scale either (a small draw's kernel is mostly its start, a tile
holds most of a draw's work, memory is shared): `kernel_losses` names the kernels whose time on t
threads is furthest above a perfect split of their 1-thread time, which is where to look next.
"""
from __future__ import annotations


def _median(run: dict, key: str):
    return run["summary"][key]["median"]


def _reference(run: dict, key: str):
    return (run["summary"].get(key) or {}).get("median")   # (absent in runs saved before it was timed)


def _ratio(a, b):
    return None if a is None or not b else a / b


def amdahl_ceiling(serial_share: float, threads: int) -> float:
    """The largest speed-up on `threads` threads of work whose `serial_share` cannot be split."""
    return 1.0 / (serial_share + (1.0 - serial_share) / threads)


KERNELS_LISTED = 8   # the kernels furthest from a perfect split, per multi-thread run


def kernel_losses(base: dict, run: dict, top: int = KERNELS_LISTED) -> list[dict]:
    """The `top` kernels of `run` (on t threads) that lose the most time against a perfect split
    of their time in the 1-thread run `base`: lost = median ms on t threads - median ms on 1 / t
    (negative: better than a perfect split), with both medians, the calls a frame and the
    speed-up; largest loss first (ties by name)."""
    t = run["threads"]
    one = base["summary"].get("kernels") or {}
    many = run["summary"].get("kernels") or {}
    rows = []
    for name in sorted(set(one) | set(many)):
        a = (one.get(name) or {}).get("ms", {}).get("median") or 0.0
        b = (many.get(name) or {}).get("ms", {}).get("median") or 0.0
        if not a and not b:
            continue
        calls = (many.get(name) or one.get(name) or {}).get("calls", {}).get("median")
        rows.append({"kernel": name, "calls": calls, "ms_1t": a, "ms": b, "speedup": _ratio(a, b),
                     "lost_ms": b - a / t})
    rows.sort(key=lambda r: (-r["lost_ms"], r["kernel"]))
    return rows[:top]


def thread_scaling(runs: list[dict]) -> list[dict]:
    """For each run on more than 1 thread that has a 1-thread run of the same preset and size:
    its speed-ups against it (frame, kernels, Python side; medians), the Python-side share of the
    1-thread frame, the Amdahl ceiling that share allows, and the kernels that lose the most
    time against a perfect split (`kernel_losses`)."""
    single = {(r["preset"], r["width"], r["height"]): r for r in runs if r["threads"] == 1}
    out = []
    for r in runs:
        base = single.get((r["preset"], r["width"], r["height"]))
        if r["threads"] <= 1 or base is None:
            continue
        frame1, python1 = _median(base, "frame"), _median(base, "python")
        share = None if frame1 is None or python1 is None or frame1 <= 0 else min(max(python1 / frame1, 0.0), 1.0)
        out.append({
            "preset": r["preset"], "width": r["width"], "height": r["height"], "threads": r["threads"],
            "frame_speedup": _ratio(frame1, _median(r, "frame")),
            "kernel_speedup": _ratio(_median(base, "kernel"), _median(r, "kernel")),
            "python_speedup": _ratio(python1, _median(r, "python")),
            "python_share_1t": share,
            "ceiling": None if share is None else amdahl_ceiling(share, r["threads"]),
            # The references timed beside the frames: the 8-bit conversion alone (memory-bound)
            # and the register-only kernels (the cores alone; bench.reference): latency-bound
            # ("compute") and throughput-bound.
            "convert_speedup": _ratio(_reference(base, "convert_alone"), _reference(r, "convert_alone")),
            "compute_speedup": _ratio(_reference(base, "compute_alone"), _reference(r, "compute_alone")),
            "throughput_speedup": _ratio(_reference(base, "throughput_alone"), _reference(r, "throughput_alone")),
            "kernels": kernel_losses(base, r),
        })
    return out
