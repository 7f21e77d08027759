"""`python -m bench --scene orbit`: the orbit scene (softgfx.orbit) timed frame by frame.

A user's own moving scene rather than the game: more than 50,000 triangles, textured,
normal-mapped and shadowed, the camera circling it, so every frame redraws every pixel. Each thread
count runs in its own process (`python -m bench.orbit WxH ... --frames N --warmup W` prints one JSON
line per size), with NUMBA_NUM_THREADS set, as the flight's runs do; `--in-process` switches with
numba.set_num_threads instead. The table gives, per size and thread count, the passes (the light's
depth map, the lit scene, the 8-bit conversion by softgfx.post.to_rgb8), the frame in ms and in units of the latency-bound
reference kernel at 1 thread, the kernel and Python-side split, the kernel calls, the pipeline's
stages and the work, then the second thread's speed-up beside the throughput-bound reference's.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np

PASS_ROWS = (("shadow", "shadow (depth map from the light)"), ("main", "main (lit, normal-mapped, shadowed)"),
             ("convert", "8-bit conversion"))
STAGES = ("vertex", "setup", "binning", "raster", "gather", "fragment", "merge")


def measure(width: int, height: int, frames: int, warmup: int) -> dict:
    """Render warmup + frames frames of the orbit in this process; the medians and p95s."""
    from softgfx.jit import freeze_loaded_objects
    from softgfx.orbit import OrbitScene
    from softgfx.pipeline import Pipeline
    from softgfx.post import to_rgb8
    from softgfx.profiler import Profiler

    from .kernel_timer import KernelTimer
    from .reference import time_compute_reference, time_throughput_reference

    prof = Profiler(keep_frames=1)
    scene = OrbitScene(width, height, Pipeline(profiler=prof))
    rows: dict[str, list] = {}

    def add(key, value):
        rows.setdefault(key, []).append(value)

    with KernelTimer() as timer:
        for k in range(warmup + frames):
            if k == warmup:
                freeze_loaded_objects()
            timer.take()
            t0 = time.perf_counter_ns()
            prof.begin_frame()
            fb = scene.frame(k)
            with prof.section("convert"):
                to_rgb8(fb.colors[0].read_array())
            prof.end_frame()
            frame_ms = (time.perf_counter_ns() - t0) / 1e6
            events = timer.take()
            latency, throughput = time_compute_reference(), time_throughput_reference()
            if k < warmup:
                continue
            sections, counters = prof.last["sections"], prof.last["counters"]
            kernel_ms = sum(t1 - t0 for _, t0, t1 in events) / 1e6
            add("frame", frame_ms)
            add("kernel", kernel_ms)
            add("python", frame_ms - kernel_ms)
            add("kernel_calls", len(events))
            add("latency_reference", latency)
            add("throughput_reference", throughput)
            for key, _ in PASS_ROWS:
                add(key, sections.get(key, 0.0))
            for stage in STAGES:
                add("stage:" + stage, sections.get(stage, 0.0))
            add("pixels_shaded", counters.get("pixels_shaded", 0))
            add("triangles_rasterized", counters.get("triangles_rasterized", 0))
    out = {"width": width, "height": height, "frames": frames, "warmup": warmup, "triangles": scene.triangles}
    for key, values in rows.items():
        v = np.asarray(values, np.float64)
        out[key] = {"median": float(np.median(v)), "p95": float(np.percentile(v, 95))}
    return out


def run(sizes, threads, frames: int, warmup: int, in_process: bool = False) -> list[dict]:
    """measure() for every size at every thread count: [{"threads": t, **measure(...)}, ...]."""
    results = []
    for t in threads:
        if in_process:
            import numba
            numba.set_num_threads(t)
            results += [{"threads": t, **measure(w, h, frames, warmup)} for w, h in sizes]
            continue
        env = {**os.environ, "NUMBA_NUM_THREADS": str(t)}
        cmd = [sys.executable, "-m", "bench.orbit", *(f"{w}x{h}" for w, h in sizes), "--frames", str(frames),
               "--warmup", str(warmup)]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"the orbit run at {t} thread(s) failed:\n{proc.stderr[-2000:]}")
        results += [{"threads": t, **json.loads(line)} for line in proc.stdout.splitlines() if line.startswith("{")]
    return results


def report(results: list[dict]) -> str:
    """The orbit's tables (one column per size and thread count)."""
    cols = sorted(results, key=lambda r: (r["width"] * r["height"], r["threads"]))
    ref = {(r["width"], r["height"]): r["latency_reference"]["median"] for r in cols if r["threads"] == 1}
    head = "".join(f"{str(r['width']) + 'x' + str(r['height']) + ' ' + str(r['threads']) + 't':>18}" for r in cols)
    lines = [f"orbit scene (softgfx.orbit): {cols[0]['triangles']:,} triangles, textured, normal-mapped, shadowed, "
             f"the camera circling (every pixel redrawn); {cols[0]['frames']} frames after {cols[0]['warmup']} "
             "warm-up", f"{'':44}{head}", "time per frame, ms: median / p95"]

    def row(label, key, fmt="{:.2f}", p95=True):
        cells = []
        for r in cols:
            v = r[key]
            cells.append(f"{fmt.format(v['median'])} / {fmt.format(v['p95'])}" if p95 else fmt.format(v["median"]))
        return f"  {label:42}" + "".join(f"{c:>18}" for c in cells)

    for key, label in PASS_ROWS:
        lines.append(row(label, key))
    lines.append(row("frame", "frame"))
    units = [f"{r['frame']['median'] / ref[(r['width'], r['height'])]:.1f}" if (r["width"], r["height"]) in ref
             else "-" for r in cols]
    lines.append(f"  {'frame, units of the 1t latency reference':42}" + "".join(f"{u:>18}" for u in units))
    lines.append(f"  {'fps (at the median frame)':42}" + "".join(f"{1000.0 / r['frame']['median']:>18.1f}"
                                                                 for r in cols))
    lines.append("where the frame's time goes, ms: median / p95")
    lines.append(row("inside numba kernels", "kernel"))
    lines.append(row("Python-side (outside kernels)", "python"))
    lines.append(row("kernel calls (from Python)", "kernel_calls", "{:.0f}", p95=False))
    lines.append(row("latency-bound kernel (reference)", "latency_reference"))
    lines.append(row("throughput-bound kernel (reference)", "throughput_reference"))
    lines.append("pipeline stages, both passes, ms: median / p95")
    for stage in STAGES:
        lines.append(row(stage, "stage:" + stage))
    lines.append("work per frame (median)")
    lines.append(row("triangles rasterized", "triangles_rasterized", "{:,.0f}", p95=False))
    lines.append(row("pixels shaded (fragment invocations)", "pixels_shaded", "{:,.0f}", p95=False))
    one = {(r["width"], r["height"]): r for r in cols if r["threads"] == 1}
    multi = [r for r in cols if r["threads"] > 1 and (r["width"], r["height"]) in one]
    if multi:
        lines.append("thread scaling against 1 thread (median ratios)")
        for r in multi:
            base = one[(r["width"], r["height"])]
            ratio = {k: base[k]["median"] / r[k]["median"] for k in ("frame", "throughput_reference")}
            stages = ", ".join(f"{s} {base['stage:' + s]['median'] / r['stage:' + s]['median']:.2f}x"
                               for s in ("raster", "fragment") if r["stage:" + s]["median"] > 0)
            lines.append(f"  {r['width']}x{r['height']} {r['threads']}t: frame {ratio['frame']:.2f}x "
                         f"({stages}); throughput-bound reference {ratio['throughput_reference']:.2f}x")
    return "\n".join(lines)


def main(argv=None) -> int:
    import argparse

    def size(text):   # (python -m bench checked the sizes it passes)
        w, _, h = text.lower().partition("x")
        return int(w), int(h)

    p = argparse.ArgumentParser(prog="python -m bench.orbit", description="one thread count's orbit run "
                                "(python -m bench --scene orbit runs and reports them all)")
    p.add_argument("sizes", type=size, nargs="+")
    p.add_argument("--frames", type=int, default=60)
    p.add_argument("--warmup", type=int, default=5)
    args = p.parse_args(argv)
    for w, h in args.sizes:
        print(json.dumps(measure(w, h, args.frames, args.warmup)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
