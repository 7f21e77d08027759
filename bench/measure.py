"""Render one configuration (preset, size) of the benchmark flight in this process and summarise it.

`run_config` renders the warm-up frames, then the measured frames, each through a PassProfiler
(pass and stage sections, work counters) with a KernelTimer around it (time inside numba
kernels). Per measured frame it keeps:

    frame_ms          the "frame" section: the whole GameRenderer.render call
    passes            {pass: ms} for shadow, main, hologram, bloom, composite
    outside_passes_ms frame minus the sum of the passes (scene setup between passes: model
                      matrices, asteroid meshes rebuilt when the world respawns one)
    stages            {stage: ms}: vertex, setup, binning, raster, gather, fragment (with interpolation),
                      fragment:<program>, merge, summed over the frame's draws
    kernel_ms         time inside numba entry kernels (bench.kernel_timer), in total and per pass
    python_ms         frame minus kernel time: the Python-side cost of the frame (the interpreter,
                      numpy calls and allocations between kernels, validation, uniform packing);
                      also per pass and per stage, and split in two: inside the pipeline's stage
                      sections (numpy glue around the stage kernels) and between them (draw-call
                      validation, uniform packing, matrices, clears, the post-processing wrappers)
    composite split   the composite pass runs FXAA's luma pre-pass (with FXAA's history: the luma
                      compared with the last frame's, and the blocks to decide again) and one fused
                      kernel doing FXAA + bloom add + vignette + conversion to 8-bit; the
                      conversion is fused (not a pass of its own). For reference, convert_ms
                      times softgfx.post.composite_to_rgb8 alone on the frame's colour target
                      (no bloom, no vignette) after the frame: what an unfused conversion costs;
                      compute_ms and throughput_ms time bench.reference's two register-only kernels
                      (latency-bound, throughput-bound) after the frame: what the cores give at the
                      run's thread count, apart from softgfx.
    counters          the pipeline's work counters, per frame and per pass
    bytes             the render-target traffic estimate (bench.traffic)
"""
from __future__ import annotations

import time
from bisect import bisect_right
from contextlib import nullcontext

import numpy as np

from softgfx.jit import freeze_loaded_objects

from .flight import benchmark_worlds, flight_window, preset_options
from .kernel_timer import KernelTimer
from .machine import CpuLoad
from .profiler import FRAME, PASSES, PassProfiler
from .reference import time_compute_reference, time_throughput_reference
from .stats import summarize
from .traffic import frame_bytes

COUNTERS = ("draws", "triangles_submitted", "triangles_culled", "triangles_clipped", "triangles_rasterized",
            "invalid", "outside", "empty", "fragments_passed", "pixels_shaded", "pixels_cached",
            "fxaa_blocks_planned", "fxaa_blocks", "damaged_blocks", "screen_blocks", "composited_blocks")
# softgfx.post.fxaa / fxaa_history: the luma pre-pass (with the history: compare, then the blocks to re-plan)
LUMA_KERNELS = ("_luma_kernel", "_luma_changes_kernel", "_replan_kernel")
FUSED_COMPOSITE_KERNELS = ("_fxaa_composite_kernel", "_fxaa_history_composite_kernel",
                           "_composite_kernel")                      # softgfx.post.composite


def program_outputs() -> dict:
    """{program name: colour outputs} of the game's shader programs."""
    from game.render.programs import asteroid, hologram, sprite, surface
    return {m.PROGRAM.name: m.PROGRAM.outputs for m in (asteroid, hologram, sprite, surface)}


def renderer_options(renderer) -> dict:
    """The renderer's effective options (defaults filled in) as a plain dict."""
    from dataclasses import asdict
    return asdict(renderer.options)


class _Spans:
    """Non-overlapping named time spans, sorted by start: which one holds a moment."""

    def __init__(self, spans):
        self.spans = sorted(spans, key=lambda s: s[1])
        self.starts = [s[1] for s in self.spans]

    def name_at(self, t: int) -> str | None:
        i = bisect_right(self.starts, t) - 1
        if i >= 0 and t <= self.spans[i][2]:
            return self.spans[i][0]
        return None


def frame_record(frame: dict, kernel_events: list, world, t_origin: int) -> dict:
    """One measured frame as plain numbers (see the module docstring); trace times are relative
    to `t_origin` (ns)."""
    sections = frame["sections"]
    passes = {p: float(sections.get(p, 0.0)) for p in PASSES}
    frame_ms = float(sections.get(FRAME, 0.0))
    stages = {k: float(v) for k, v in sections.items() if k not in PASSES and k != FRAME}
    pass_spans = _Spans([(n, a, b) for n, a, b in frame["trace"] if n in PASSES])
    # Stage sections do not overlap, except "fragment:<program>" inside "fragment".
    stage_spans = _Spans([(n, a, b) for n, a, b in frame["trace"]
                          if n not in PASSES and n != FRAME and not n.startswith("fragment:")])
    kernel_by_stage: dict[str, float] = {}
    kernel_by_pass = {p: 0.0 for p in PASSES}
    kernel_by_pass["outside passes"] = 0.0
    calls_by_pass = dict.fromkeys(kernel_by_pass, 0)
    kernels: dict[str, list] = {}
    composite_split = {"luma": 0.0, "fused": 0.0}
    total_kernel = 0.0
    for name, a, b in kernel_events:
        ms = (b - a) / 1e6
        total_kernel += ms
        where = pass_spans.name_at(a) or "outside passes"
        kernel_by_pass[where] += ms
        calls_by_pass[where] += 1
        stage = stage_spans.name_at(a)
        if stage is not None:
            kernel_by_stage[stage] = kernel_by_stage.get(stage, 0.0) + ms
        entry = kernels.setdefault(name, [0, 0.0])
        entry[0] += 1
        entry[1] += ms
        if where == "composite":
            base = name.rsplit(".", 1)[-1]
            if base in LUMA_KERNELS:
                composite_split["luma"] += ms
            elif base in FUSED_COMPOSITE_KERNELS:
                composite_split["fused"] += ms
    outside = frame_ms - sum(passes.values())
    python_by_pass = {p: passes[p] - kernel_by_pass[p] for p in PASSES}
    python_by_pass["outside passes"] = outside - kernel_by_pass["outside passes"]
    composite_split["python"] = passes["composite"] - composite_split["luma"] - composite_split["fused"]
    top_stages = {k: v for k, v in stages.items() if not k.startswith("fragment:")}
    python_by_stage = {k: v - kernel_by_stage.get(k, 0.0) for k, v in top_stages.items()}
    in_stages = sum(python_by_stage.values())
    python_split = {"in_stages": in_stages, "between_stages": frame_ms - total_kernel - in_stages}
    return {
        "frame_ms": frame_ms,
        "passes": passes,
        "outside_passes_ms": outside,
        "stages": stages,
        "kernel_ms": total_kernel,
        "kernel_ms_by_pass": kernel_by_pass,
        "python_ms": frame_ms - total_kernel,
        "python_ms_by_pass": python_by_pass,
        "python_ms_by_stage": python_by_stage,
        "python_split": python_split,
        "composite_split": composite_split,
        "kernels": {k: {"calls": v[0], "ms": v[1]} for k, v in kernels.items()},
        # Entry-kernel calls (each a dispatch from Python and, for parallel ones, a wake-up of
        # the thread pool), in all and by pass.
        "kernel_calls": len(kernel_events),
        "kernel_calls_by_pass": calls_by_pass,
        "counters": {k: int(frame["counters"].get(k, 0)) for k in COUNTERS},
        "pass_counters": frame.get("pass_counters", {}),
        "shaded": frame.get("shaded", {}),
        "batches": frame.get("batches", {}),
        "world": {"tick": int(world.tick), "asteroids": int(np.count_nonzero(world.ast_active)),
                  "lasers": int(np.count_nonzero(world.las_active)),
                  "explosions": int(np.count_nonzero(world.exp_active)), "score": int(world.score),
                  "flash": float(world.flash)},
        "trace": [[n, (a - t_origin) / 1e3, (b - a) / 1e3] for n, a, b in frame["trace"]],
        "kernel_trace": [[n, (a - t_origin) / 1e3, (b - a) / 1e3] for n, a, b in kernel_events],
    }


def time_conversion(renderer, out: np.ndarray) -> float:
    """ms of composite_to_rgb8 alone (colour target -> 8-bit, no bloom, no vignette) into `out`."""
    from softgfx.post import composite_to_rgb8
    t0 = time.perf_counter_ns()
    composite_to_rgb8(renderer.color.read_array(), None, None, 0.0, out)
    return (time.perf_counter_ns() - t0) / 1e6


def render_frames(renderer, worlds, warmup: int, *, kernel_timing: bool = True, convert: bool = True,
                  keep_trace: bool = True) -> list[dict]:
    """Render every (index, world) of `worlds` with `renderer` (its profiler a PassProfiler);
    returns the records of the frames with index >= warmup."""
    outputs = program_outputs()
    options = renderer_options(renderer)
    records = []
    t_origin = None
    convert_out = np.empty((renderer.height, renderer.width, 3), np.uint8)
    timer = KernelTimer() if kernel_timing else None
    with (timer if timer is not None else nullcontext()):
        for index, world in worlds:
            if index >= warmup and not records:
                freeze_loaded_objects()   # as the game does before it plays (softgfx.jit)
            if timer is not None:
                timer.take()
            renderer.render(world)
            events = timer.take() if timer is not None else []
            if index < warmup:
                if convert:
                    time_conversion(renderer, convert_out)  # the first call loads the kernel
                    time_compute_reference()
                    time_throughput_reference()
                continue
            frame = renderer.profiler.frames[-1]
            if t_origin is None:
                t_origin = frame["trace"][-1][1] if frame["trace"] else time.perf_counter_ns()
            rec = frame_record(frame, events, world, t_origin)
            if timer is None or not timer.available:
                rec["kernel_ms"] = rec["python_ms"] = rec["kernel_calls"] = None
                rec["kernel_calls_by_pass"] = {k: None for k in rec["kernel_calls_by_pass"]}
                rec["python_ms_by_pass"] = {k: None for k in rec["python_ms_by_pass"]}
                rec["python_ms_by_stage"] = {k: None for k in rec["python_ms_by_stage"]}
                rec["python_split"] = {k: None for k in rec["python_split"]}
            if not keep_trace:
                rec["trace"], rec["kernel_trace"] = [], []
            rec["bytes"] = frame_bytes(renderer.width, renderer.height, options,
                                       {**frame, "flash": float(world.flash)}, outputs)
            rec["convert_ms"] = time_conversion(renderer, convert_out) if convert else None
            rec["compute_ms"] = time_compute_reference() if convert else None
            rec["throughput_ms"] = time_throughput_reference() if convert else None
            records.append(rec)
    return records


def _summaries(records: list[dict], get) -> dict:
    return summarize([get(r) for r in records])


def summarize_records(records: list[dict]) -> dict:
    """Median / p95 / mean / min / max of every per-frame figure of a configuration."""
    out = {
        "frame": _summaries(records, lambda r: r["frame_ms"]),
        "passes": {p: _summaries(records, lambda r, p=p: r["passes"][p]) for p in PASSES},
        "outside_passes": _summaries(records, lambda r: r["outside_passes_ms"]),
        "kernel": _summaries(records, lambda r: r["kernel_ms"]),
        "python": _summaries(records, lambda r: r["python_ms"]),
        "python_by_pass": {p: _summaries(records, lambda r, p=p: r["python_ms_by_pass"][p])
                           for p in (*PASSES, "outside passes")},
        "kernel_by_pass": {p: _summaries(records, lambda r, p=p: r["kernel_ms_by_pass"][p])
                           for p in (*PASSES, "outside passes")},
        "python_split": {k: _summaries(records, lambda r, k=k: r["python_split"][k])
                         for k in ("in_stages", "between_stages")},
        "composite_split": {k: _summaries(records, lambda r, k=k: r["composite_split"][k])
                            for k in ("luma", "fused", "python")},
        "convert_alone": _summaries(records, lambda r: r["convert_ms"]),
        "compute_alone": _summaries(records, lambda r: r.get("compute_ms")),
        "throughput_alone": _summaries(records, lambda r: r.get("throughput_ms")),
        "counters": {c: _summaries(records, lambda r, c=c: r["counters"][c]) for c in COUNTERS},
        "bytes_total": _summaries(records, lambda r: r["bytes"]["total"]),
        "bytes_by_pass": {p: _summaries(records, lambda r, p=p: r["bytes"]["passes"].get(p, 0)) for p in PASSES},
    }
    stage_names = sorted({s for r in records for s in r["stages"]})
    out["stages"] = {s: _summaries(records, lambda r, s=s: r["stages"].get(s, 0.0)) for s in stage_names}
    out["python_by_stage"] = {s: _summaries(records, lambda r, s=s: r["python_ms_by_stage"].get(s, 0.0))
                              for s in stage_names if not s.startswith("fragment:")}
    kernel_names = sorted({k for r in records for k in r["kernels"]})
    out["kernels"] = {k: {"ms": _summaries(records, lambda r, k=k: r["kernels"].get(k, {}).get("ms", 0.0)),
                          "calls": _summaries(records, lambda r, k=k: r["kernels"].get(k, {}).get("calls", 0))}
                      for k in kernel_names}
    med = out["frame"]["median"]
    out["fps"] = {"at_median": 1000.0 / med if med else None,
                  "at_p95": 1000.0 / out["frame"]["p95"] if out["frame"]["p95"] else None,
                  "mean": 1000.0 * len(records) / sum(r["frame_ms"] for r in records) if records else None}
    return out


def _median_or_none(values: list):
    """The median of the values, or None when any is None (not measured) or there are none."""
    if not values or any(v is None for v in values):
        return None
    return float(np.median(values))


def work_figures(records: list[dict], width: int, height: int) -> dict:
    """Per-frame medians of the work counts and the derived ratios (overdraw, bytes)."""
    pixels = width * height

    def med(get):
        return float(np.median([get(r) for r in records])) if records else None

    def pc(r, p, c):
        return r["pass_counters"].get(p, {}).get(c, 0)

    screen_passed = med(lambda r: pc(r, "main", "fragments_passed") + pc(r, "hologram", "fragments_passed"))
    screen_shaded = med(lambda r: pc(r, "main", "pixels_shaded") + pc(r, "hologram", "pixels_shaded"))
    return {
        "screen_pixels": pixels,
        "triangles_submitted": med(lambda r: r["counters"]["triangles_submitted"]),
        "triangles_culled": med(lambda r: r["counters"]["triangles_culled"]),
        "triangles_clipped": med(lambda r: r["counters"]["triangles_clipped"]),
        "triangles_rasterized": med(lambda r: r["counters"]["triangles_rasterized"]),
        "pixels_shaded": med(lambda r: r["counters"]["pixels_shaded"]),
        # Visible pixels of repeated opaque draws served from the shade cache (copied, or resolved
        # from kept values) instead of being shaded.
        "pixels_cached": med(lambda r: r["counters"].get("pixels_cached", 0)),
        # The share of FXAA's 8x8 blocks decided again (the rest kept their plans: the luma around
        # them did not change); 1.0 without the history.
        "fxaa_replanned": med(lambda r: r["counters"]["fxaa_blocks_planned"] / r["counters"]["fxaa_blocks"]
                              if r["counters"].get("fxaa_blocks") else 1.0),
        # The share of the screen's 8x8 blocks redrawn (softgfx.damage; 1.0 without it), and of the
        # output's blocks composited again.
        "damaged": med(lambda r: r["counters"]["damaged_blocks"] / r["counters"]["screen_blocks"]
                       if r["counters"].get("screen_blocks") else 1.0),
        "composited": med(lambda r: r["counters"]["composited_blocks"] / r["counters"]["fxaa_blocks"]
                          if r["counters"].get("fxaa_blocks") else 1.0),
        "fragments_passed": med(lambda r: r["counters"]["fragments_passed"]),
        "draws": med(lambda r: r["counters"]["draws"]),
        "kernel_calls": _median_or_none([r.get("kernel_calls") for r in records]),
        "kernel_calls_by_pass": {p: _median_or_none([r.get("kernel_calls_by_pass", {}).get(p) for r in records])
                                 for p in (*PASSES, "outside passes")},
        "screen_fragments_passed": screen_passed,
        "screen_pixels_shaded": screen_shaded,
        # Overdraw: fragments that passed the depth test in the screen-sized passes (main and
        # hologram; not the shadow map) per screen pixel. 1.0 = every pixel written once.
        "overdraw": screen_passed / pixels if screen_passed is not None else None,
        # Shading rate: fragment-shader invocations in those passes per screen pixel (the deferred
        # opaque batch shades each visible pixel once; blended draws shade every passing fragment).
        "shading_rate": screen_shaded / pixels if screen_shaded is not None else None,
        "shadow_fragments_passed": med(lambda r: pc(r, "shadow", "fragments_passed")),
        "bytes_touched": med(lambda r: r["bytes"]["total"]),
        "bytes_by_pass": {p: med(lambda r, p=p: r["bytes"]["passes"].get(p, 0)) for p in PASSES},
        "bytes_terms_first_frame": records[0]["bytes"]["terms"] if records else [],
        "frames_with_laser": sum(1 for r in records if r["world"]["lasers"]),
        "frames_with_explosion": sum(1 for r in records if r["world"]["explosions"]),
        "score_range": [min(r["world"]["score"] for r in records), max(r["world"]["score"] for r in records)]
        if records else None,
    }


def run_config(preset: str, width: int, height: int, frames: int, warmup: int, seed: int | None = None, *,
               kernel_timing: bool = True, keep_trace: bool = True, keep_frames: bool = True,
               renderer_hook=None, worlds=None) -> dict:
    """Render one configuration and return its result dict (summary, work, per-frame series).

    `renderer_hook(renderer)` may change the renderer before the first frame (the sweep uses it);
    `worlds` replaces the benchmark flight (an iterable of (index, world))."""
    from game.render.frame import GameRenderer
    options = preset_options(preset)
    prof = PassProfiler(keep_frames=2)
    t0 = time.perf_counter()
    renderer = GameRenderer(width, height, profiler=prof, **options)
    build_s = time.perf_counter() - t0
    if renderer_hook is not None:
        renderer_hook(renderer)
    flight = None
    if worlds is None:
        flight = flight_window(warmup, frames, seed)
        worlds = benchmark_worlds(warmup, frames, seed)
    with CpuLoad() as load:
        records = render_frames(renderer, worlds, warmup, kernel_timing=kernel_timing, keep_trace=keep_trace)
    if not records:
        raise RuntimeError("no frame was measured")
    result = {
        "preset": preset,
        "options": renderer_options(renderer),
        "width": width,
        "height": height,
        "frames": len(records),
        "warmup": warmup,
        "flight": flight,
        "renderer_build_s": build_s,
        "cpu_load": load.result(),
        "kernel_timing": bool(kernel_timing),
        "summary": summarize_records(records),
        "work": work_figures(records, width, height),
        "frame_ms": [r["frame_ms"] for r in records],
    }
    if keep_frames:
        result["per_frame"] = [{k: v for k, v in r.items() if k not in ("trace", "kernel_trace")} for r in records]
    if keep_trace:
        result["trace_frames"] = [{"trace": r["trace"], "kernel_trace": r["kernel_trace"]} for r in records]
    return result


def merge_rounds(runs: list[dict]) -> dict:
    """One result for the rounds of one configuration (the same preset, size and thread count,
    measured one after the other in fresh processes): the measured frames pooled in round order,
    the summary and the work figures computed again over all of them. Adds 'rounds' and
    'round_frame_medians' (each round's median frame, ms); the trace frames of a round follow the
    last one's on the timeline."""
    if not runs:
        raise ValueError("merge_rounds needs at least one run")
    medians = [float(np.median(r["frame_ms"])) for r in runs]
    if len(runs) == 1:
        return {**runs[0], "rounds": 1, "round_frame_medians": medians}
    if any("per_frame" not in r for r in runs):
        raise ValueError("merge_rounds needs the per-frame records of every round")
    first = runs[0]
    records = [f for r in runs for f in r["per_frame"]]
    merged = {**first, "frames": len(records), "summary": summarize_records(records),
              "work": work_figures(records, first["width"], first["height"]),
              "frame_ms": [f for r in runs for f in r["frame_ms"]], "per_frame": records,
              "renderer_build_s": float(np.median([r["renderer_build_s"] for r in runs])),
              "cpu_load": _pooled_load([r["cpu_load"] for r in runs]),
              "rounds": len(runs), "round_frame_medians": medians}
    if all("trace_frames" in r for r in runs):
        frames, shift = [], 0.0
        for r in runs:
            end = 0.0
            for fr in r["trace_frames"]:
                moved = {k: [[n, ts + shift, dur] for n, ts, dur in fr[k]] for k in ("trace", "kernel_trace")}
                frames.append(moved)
                end = max([end] + [ts + dur for _, ts, dur in moved["trace"]])
            shift = end + 1000.0   # (a millisecond between rounds)
        merged["trace_frames"] = frames
    return merged


def _pooled_load(loads: list[dict]) -> dict:
    """CpuLoad results of several spans as one (shares weighted by wall time)."""
    wall = sum(l["wall_s"] for l in loads)
    own = sum(l["own_cpu_s"] for l in loads)
    others = None if any(l["others_cpu_s"] is None for l in loads) else sum(l["others_cpu_s"] for l in loads)
    share = None
    if others is not None and wall > 0:
        share = sum(l["others_share"] * l["wall_s"] for l in loads) / wall
    return {"wall_s": wall, "own_cpu_s": own, "others_cpu_s": others, "others_share": share}
