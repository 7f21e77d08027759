"""bench: the renderer's benchmark and profiler, `python -m bench` (see `python -m bench --help`).

It flies the deterministic benchmark flight (game.flight, seed FLIGHT_SEED, the autopilot: lasers,
explosions, the hologram and the score on screen) through `game.render.GameRenderer` at each
requested resolution, thread count and quality preset, and reports per pass and per frame times
(median and p95), the work done (triangles, pixels shaded, overdraw, render-target bytes), and
the JIT's cold-compile and warm-start times. It writes JSON (`--json`), a Chrome trace (`--trace`),
a chart (`--chart`), compares against a saved run (`--compare`) and sweeps resolution and
triangle count (`--sweep`).

Modules, one job each:
    cli         the command line: parses options, runs everything, prints and writes the outputs
    flight      the benchmark flight (which ticks are rendered) and the quality presets
    profiler    a softgfx Profiler that also keeps per-pass work counters
    kernel_timer  times every numba entry kernel call (to split kernel time from Python time)
    measure     renders one configuration and summarises its frames
    traffic     the model of render-target bytes touched per frame
    stats       median / p95 summaries
    worker      the subprocess side: one thread count per process (NUMBA_NUM_THREADS)
    jit_timing  cold-compile and warm-start subprocess timings
    sweep       cost against pixel count and against triangle count
    machine     CPU model, cores, versions, and how busy the machine was
    report      the printed tables
    trace       Chrome Trace Event output
    chart       matplotlib charts (imported lazily)
    compare     ratios against a saved run

This package does not import numba or the renderer at import time: the parent process only
orchestrates; the rendering happens in worker subprocesses (or in-process with --in-process).
"""
from __future__ import annotations

SCHEMA = "softgfx-bench/1"

__all__ = ["SCHEMA"]
