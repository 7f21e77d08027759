"""The `python -m bench` command line: run the configurations, print the tables, write the files.

Thread counts: each thread count runs in its own subprocess with NUMBA_NUM_THREADS set (numba's
pool size is fixed when it starts; a separate process per count is the reliable way, and keeps
the runs independent). `--in-process` instead runs everything in this process and switches with
numba.set_num_threads(n), which works up to this process's NUMBA_NUM_THREADS (quicker to start;
used by the tests).

Exit status: 0; 1 when --fail-on-slower is given and --compare found a figure slower than the
threshold; 2 for bad arguments; 3 when a benchmark run failed.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys

from . import SCHEMA
from .flight import PRESETS, TICKS_PER_FRAME
from .machine import machine_info
from .scaling import thread_scaling

DEFAULT_SIZES = "806x453,1152x648"
DEFAULT_THREADS = "1,2"
DEFAULT_SWEEP_SIZES = "320x180,480x270,640x360,806x453,960x540,1152x648,1280x720"
DEFAULT_SWEEP_SUBDIVISIONS = "1,2,3,4,5"
DEFAULT_SWEEP_ASTEROIDS = "4,8,16,32"
SCENES = ("flight", "orbit")
MAX_SIDE = 8192
MAX_THREADS = 256
EXIT_OK, EXIT_SLOWER, EXIT_USAGE, EXIT_FAILED = 0, 1, 2, 3


def parse_sizes(text: str) -> list[tuple[int, int]]:
    """'806x453,1152x648' -> [(806, 453), (1152, 648)]; argparse error on anything else."""
    out = []
    for part in text.split(","):
        part = part.strip().lower()
        w, sep, h = part.partition("x")
        if not sep or not w.isdigit() or not h.isdigit():
            raise argparse.ArgumentTypeError(f"sizes are WIDTHxHEIGHT, comma separated; got {part!r}")
        w, h = int(w), int(h)
        if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
            raise argparse.ArgumentTypeError(f"size {part!r}: sides must be in 1..{MAX_SIDE}")
        if (w, h) not in out:
            out.append((w, h))
    return out


def _int_list(text: str, what: str, lo: int, hi: int) -> list[int]:
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part.isdigit() or not lo <= int(part) <= hi:
            raise argparse.ArgumentTypeError(f"{what} must be integers in {lo}..{hi}, comma separated; got {part!r}")
        if int(part) not in out:
            out.append(int(part))
    return out


def parse_threads(text: str) -> list[int]:
    return _int_list(text, "thread counts", 1, MAX_THREADS)


def parse_subdivisions(text: str) -> list[int]:
    return _int_list(text, "subdivisions", 0, 7)


def parse_asteroids(text: str) -> list[int]:
    return _int_list(text, "asteroid counts", 1, 512)


def parse_presets(text: str) -> list[str]:
    out = list(dict.fromkeys(p.strip() for p in text.split(",")))
    for p in out:
        if p not in PRESETS:
            raise argparse.ArgumentTypeError(f"unknown preset {p!r}; choose from {', '.join(PRESETS)}")
    return out


def _count(lo: int):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if v < lo:
            raise argparse.ArgumentTypeError(f"must be at least {lo}, got {v}")
        return v
    return parse


def _fraction(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 <= v < 100.0:
        raise argparse.ArgumentTypeError(f"threshold must be in [0, 100), got {v}")
    return v


def _seconds(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not 0.0 <= v <= 3600.0:
        raise argparse.ArgumentTypeError(f"seconds must be in [0, 3600], got {text!r}")
    return v


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m bench",
        description="Benchmark and profile the SpaceFlight renderer on the deterministic benchmark flight "
                    "(seed 7, the autopilot: lasers, explosions, hologram and score on screen).")
    p.add_argument("--scene", choices=SCENES, default=SCENES[0],
                   help="flight: the game's benchmark flight (default); orbit: softgfx's orbit scene "
                        "(50,000+ triangles, normal-mapped and shadowed, the camera circling: every pixel "
                        "redrawn each frame, as in a user's own moving scene), timed at --sizes, "
                        "--threads, --frames and --warmup (the other options are the flight's)")
    p.add_argument("--frames", type=_count(1), default=120, help="measured frames per configuration (120)")
    p.add_argument("--warmup", type=_count(0), default=10,
                   help="warm-up frames before them (10; at least 3 keep compiles and the shade cache's "
                        "first fills out of the measured frames)")
    p.add_argument("--sizes", type=parse_sizes, default=parse_sizes(DEFAULT_SIZES),
                   help=f"resolutions, WIDTHxHEIGHT comma separated ({DEFAULT_SIZES})")
    p.add_argument("--threads", type=parse_threads, default=parse_threads(DEFAULT_THREADS),
                   help=f"numba thread counts, comma separated ({DEFAULT_THREADS})")
    p.add_argument("--preset", type=parse_presets, default=["full"],
                   help="quality presets, comma separated: full (the write-up's quality, default), "
                        "fast (bloom at 1/2 resolution), nocache (full with nothing kept between frames: "
                        "no damage tracking, shade cache, FXAA history or pre-rendered sky; the same "
                        "picture); each is reported separately")
    p.add_argument("--rounds", type=_count(1), default=1,
                   help="measure each configuration this many times, each time in a fresh process, the "
                        "thread counts in turn (1,2 then 2,1, ...), and pool the frames (1): a machine "
                        "shared with others drifts in speed over minutes, and alternating makes the drift "
                        "weigh on every thread count alike; the table shows the medians of the fastest "
                        "and the slowest round")
    p.add_argument("--seed", type=_count(0), default=None, help="flight seed (default: game.flight.FLIGHT_SEED)")
    p.add_argument("--no-jit", action="store_true", help="skip the cold-compile / warm-start timings (slow)")
    p.add_argument("--json", metavar="FILE", help="write every figure, with the machine's description, as JSON")
    p.add_argument("--trace", metavar="FILE", help="write a Chrome Trace Event file (Perfetto, chrome://tracing)")
    p.add_argument("--chart", metavar="FILE.png", help="write a stacked-bar chart of the passes (matplotlib)")
    p.add_argument("--compare", metavar="OLD.json", help="compare with a run saved with --json")
    p.add_argument("--threshold", type=_fraction, default=0.10,
                   help="--compare flags figures slower than old x (1 + threshold) (0.10)")
    p.add_argument("--fail-on-slower", action="store_true",
                   help="exit with status 1 when --compare flags a slower figure")
    p.add_argument("--sweep", action="store_true",
                   help="also measure cost against pixel count and against triangle count")
    p.add_argument("--sweep-sizes", type=parse_sizes, default=parse_sizes(DEFAULT_SWEEP_SIZES),
                   help=f"the sweep's resolutions ({DEFAULT_SWEEP_SIZES})")
    p.add_argument("--sweep-subdivisions", type=parse_subdivisions, default=parse_subdivisions(DEFAULT_SWEEP_SUBDIVISIONS),
                   help=f"asteroid icosphere subdivisions for the triangle sweep ({DEFAULT_SWEEP_SUBDIVISIONS})")
    p.add_argument("--sweep-asteroids", type=parse_asteroids, default=parse_asteroids(DEFAULT_SWEEP_ASTEROIDS),
                   help=f"asteroid counts for the triangle sweep ({DEFAULT_SWEEP_ASTEROIDS})")
    p.add_argument("--sweep-frames", type=_count(1), default=20, help="measured frames per sweep point (20)")
    p.add_argument("--sweep-warmup", type=_count(0), default=3, help="warm-up frames per sweep point (3)")
    p.add_argument("--sweep-chart", metavar="FILE.png",
                   help="the sweep's chart (default with --chart: FILE_sweep.png beside it)")
    p.add_argument("--window", type=_seconds, default=0.0, metavar="SECONDS",
                   help="also play the flight's first SECONDS in the game's real window at its default "
                        "settings (python -m game --replay ... --exit-at-end --frame-log) and report its "
                        "frame rate and how many ticks got a frame; needs a display (xvfb-run -a works)")
    p.add_argument("--threading-layer", choices=("default", "omp", "tbb", "workqueue"), default="default",
                   help="numba threading layer for the workers (NUMBA_THREADING_LAYER)")
    p.add_argument("--in-process", action="store_true",
                   help="run in this process, switching threads with numba.set_num_threads")
    p.add_argument("--no-kernel-timing", action="store_true",
                   help="do not time kernel calls (no kernel / Python-side split)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    return p


class BenchError(Exception):
    """A run failed; the message says which."""


def _worker_env(args, threads: int) -> dict:
    env = {"NUMBA_NUM_THREADS": str(threads)}
    if args.threading_layer != "default":
        env["NUMBA_THREADING_LAYER"] = args.threading_layer
    return env


def _run_task(args, spec: dict, threads: int) -> dict:
    """Run a worker task with `threads` numba threads, in a subprocess or (--in-process) here."""
    from .worker import WorkerError, run_in_process_with_threads, run_in_subprocess
    spec = {**spec, "threads": threads, "progress": not args.quiet}
    if args.in_process:
        return run_in_process_with_threads(spec, threads)
    try:
        return run_in_subprocess(spec, _worker_env(args, threads))[0]
    except WorkerError as e:
        raise BenchError(str(e)) from e


def run_benchmark(args, argv: list[str]) -> dict:
    """Everything the options ask for, as the result dict that --json writes."""
    from .flight import flight_window
    from .measure import merge_rounds
    from .worker import WorkerError
    result = {"schema": SCHEMA, "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(),
              "command": ["python", "-m", "bench", *argv], "machine": machine_info()}
    configs = [{"preset": p, "width": w, "height": h} for p in args.preset for w, h in args.sizes]
    result["settings"] = {
        "frames": args.frames, "warmup": args.warmup, "sizes": [list(s) for s in args.sizes],
        "threads": args.threads, "presets": args.preset, "preset_options": {p: PRESETS[p] for p in args.preset},
        "seed": args.seed, "ticks_per_frame": TICKS_PER_FRAME,
        "flight": None, "thread_control": ("numba.set_num_threads in one process" if args.in_process else
                                           "one subprocess per thread count with NUMBA_NUM_THREADS"),
        "threading_layer_requested": args.threading_layer, "kernel_timing": not args.no_kernel_timing,
        "trace_kept": bool(args.trace), "rounds": args.rounds,
    }
    rounds: dict[tuple, list] = {}
    for k in range(args.rounds):
        for t in (args.threads if k % 2 == 0 else args.threads[::-1]):
            spec = {"task": "measure", "configs": configs, "frames": args.frames, "warmup": args.warmup,
                    "seed": args.seed, "kernel_timing": not args.no_kernel_timing, "trace": bool(args.trace)}
            out = _run_task(args, spec, t)
            for run in out["runs"]:
                run["threads"] = t
                rounds.setdefault((run["preset"], run["width"], run["height"], t), []).append(run)
    runs = [merge_rounds(rs) for rs in rounds.values()]
    # Order: preset, then size, then threads (the table's columns).
    order = {(p, w, h): i for i, (p, (w, h)) in enumerate((p, s) for p in args.preset for s in args.sizes)}
    runs.sort(key=lambda r: (order[(r["preset"], r["width"], r["height"])], r["threads"]))
    result["runs"] = runs
    result["scaling"] = thread_scaling(runs)
    result["settings"]["flight"] = runs[0]["flight"] if runs else flight_window(args.warmup, args.frames, args.seed)
    layers = sorted({str(r["numba"]["threading_layer"]) for r in runs if r.get("numba")})
    result["machine"]["numba_threading_layer"] = ", ".join(layers) if layers else None
    result["jit"] = None
    if not args.no_jit:
        from .jit_timing import jit_timings
        w, h = args.sizes[0]
        t = max(args.threads)
        if not args.quiet:
            print(f"bench: JIT start-up at {w}x{h}, {t} thread(s): warm start, then a cold compile "
                  f"(an empty numba cache; a minute or more) and one with the compile helper...",
                  file=sys.stderr, flush=True)
        extra = {} if args.threading_layer == "default" else {"NUMBA_THREADING_LAYER": args.threading_layer}
        try:
            result["jit"] = jit_timings(w, h, t, preset=args.preset[0], seed=args.seed, extra_env=extra)
        except WorkerError as e:
            raise BenchError(f"JIT timing failed: {e}") from e
    result["sweep"] = None
    if args.sweep:
        t = max(args.threads)
        spec = {"task": "sweep", "sweep": {
            "pixel_sizes": [list(s) for s in args.sweep_sizes], "subdivisions": args.sweep_subdivisions,
            "asteroid_counts": args.sweep_asteroids, "triangle_size": list(args.sizes[0]),
            "frames": args.sweep_frames, "warmup": args.sweep_warmup, "seed": args.seed,
            "preset": args.preset[0]}}
        out = _run_task(args, spec, t)
        result["sweep"] = {**out["sweep"], "threads": t, "numba": out["numba"]}
    result["window"] = None
    if args.window:
        from .window import measure_window
        if not args.quiet:
            print(f"bench: the game in a window, {args.window:g} s of the flight...", file=sys.stderr,
                  flush=True)
        try:
            result["window"] = measure_window(args.window, args.seed)
        except (RuntimeError, OSError, subprocess.TimeoutExpired) as e:
            raise BenchError(f"the window run failed: {e}") from e
    result["machine"]["load_average_end"] = machine_info()["load_average"]
    return result


def _json_default(o):
    try:
        import numpy as np
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:
        pass
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_json(path, result: dict) -> None:
    doc = {**result, "runs": [{k: v for k, v in r.items() if k != "trace_frames"} for r in result["runs"]]}
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=1, default=_json_default)


def _sweep_chart_path(args) -> str | None:
    if args.sweep_chart:
        return args.sweep_chart
    if args.chart:
        stem, ext = os.path.splitext(args.chart)
        return f"{stem}_sweep{ext or '.png'}"
    return None


def run_orbit(args) -> int:
    """--scene orbit: bench.orbit at the sizes and thread counts asked; its table (and JSON)."""
    flight_only = [flag for flag, given in (("--window", args.window), ("--compare", args.compare),
                                            ("--trace", args.trace), ("--chart", args.chart),
                                            ("--sweep", args.sweep), ("--rounds", args.rounds != 1),
                                            ("--seed", args.seed is not None),
                                            ("--preset", args.preset != ["full"]),
                                            ("--fail-on-slower", args.fail_on_slower)) if given]
    if flight_only:
        print(f"python -m bench: error: {', '.join(flight_only)} measure the flight, not --scene orbit",
              file=sys.stderr)
        return EXIT_USAGE
    from . import orbit
    try:
        runs = orbit.run(args.sizes, args.threads, args.frames, args.warmup, args.in_process)
    except RuntimeError as e:
        print(f"python -m bench: a benchmark run failed: {e}", file=sys.stderr)
        return EXIT_FAILED
    print(orbit.report(runs))
    if args.json:
        try:
            with open(args.json, "w", encoding="utf-8") as f:
                json.dump({"schema": SCHEMA, "scene": "orbit", "machine": machine_info(), "runs": runs}, f, indent=1)
        except OSError as e:
            print(f"python -m bench: cannot write the outputs: {e}", file=sys.stderr)
            return EXIT_FAILED
    return EXIT_OK


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else EXIT_USAGE
    if args.fail_on_slower and not args.compare:
        parser.print_usage(sys.stderr)
        print("python -m bench: error: --fail-on-slower needs --compare OLD.json", file=sys.stderr)
        return EXIT_USAGE
    for flag, path in (("--json", args.json), ("--trace", args.trace), ("--chart", args.chart),
                       ("--sweep-chart", args.sweep_chart)):
        folder = os.path.dirname(os.path.abspath(path)) if path else None
        if folder is not None and not (os.path.isdir(folder) and os.access(folder, os.W_OK)):
            print(f"python -m bench: error: {flag} {path}: {folder} is not a writable folder", file=sys.stderr)
            return EXIT_USAGE
    if args.scene == "orbit":
        return run_orbit(args)
    if args.window:
        from .window import display_available
        if not display_available():
            print("python -m bench: error: --window needs a display (DISPLAY is unset); run it in a "
                  "virtual one: xvfb-run -a python -m bench --window ...", file=sys.stderr)
            return EXIT_USAGE
    old_runs = None
    if args.compare:
        from .compare import load_runs
        try:
            old_runs = load_runs(args.compare)
        except (OSError, ValueError) as e:
            print(f"python -m bench: error: --compare: {e}", file=sys.stderr)
            return EXIT_USAGE
    try:
        result = run_benchmark(args, list(sys.argv[1:] if argv is None else argv))
    except BenchError as e:
        print(f"python -m bench: a benchmark run failed: {e}", file=sys.stderr)
        return EXIT_FAILED
    except ValueError as e:   # e.g. more threads than NUMBA_NUM_THREADS with --in-process
        print(f"python -m bench: error: {e}", file=sys.stderr)
        return EXIT_USAGE

    from . import report
    flagged = set()
    result["compare"] = None
    if old_runs is not None:
        from .compare import compare_runs
        cmp = compare_runs(result["runs"], old_runs, args.threshold)
        cmp["old_file"] = os.path.abspath(args.compare)
        result["compare"] = cmp
        flagged = {(r["config"], r["metric"]) for r in cmp["slower"]}
    print(report.main_tables(result, flagged))
    if result["jit"]:
        print()
        print(report.jit_table(result["jit"]))
    if result["sweep"]:
        print()
        print(report.sweep_table(result["sweep"]))
    if result["window"]:
        print()
        print(report.window_table(result["window"]))
    if result["compare"]:
        print()
        print(report.compare_table(result["compare"], args.compare))

    written = []
    try:
        if args.json:
            write_json(args.json, result)
            written.append(args.json)
        if args.trace:
            from .trace import write_trace
            meta = {"schema": SCHEMA, "machine": result["machine"], "settings": result["settings"]}
            n = write_trace(args.trace, result["runs"], meta)
            written.append(f"{args.trace} ({n} slices)")
        if args.chart:
            from .chart import pass_chart
            pass_chart(result["runs"], args.chart)
            written.append(args.chart)
        sweep_path = _sweep_chart_path(args)
        if result["sweep"] and sweep_path:
            from .chart import sweep_chart
            sweep_chart(result["sweep"], sweep_path)
            written.append(sweep_path)
    except (OSError, RuntimeError) as e:
        print(f"python -m bench: cannot write the outputs: {e}", file=sys.stderr)
        return EXIT_FAILED
    if written and not args.quiet:
        print(f"bench: wrote {', '.join(written)}", file=sys.stderr)
    if result["compare"] and result["compare"]["slower"] and args.fail_on_slower:
        return EXIT_SLOWER
    return EXIT_OK
