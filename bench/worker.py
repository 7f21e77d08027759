"""The subprocess side of the benchmark: `python -m bench.worker SPEC.json OUT.json`.

numba fixes its thread pool's size when the pool starts (NUMBA_NUM_THREADS, read at import), so
the benchmark runs each thread count in its own process with NUMBA_NUM_THREADS set by the parent
(bench.cli); a fresh process per thread count also keeps one configuration's memory and caches
from leaking into the next. SPEC is a JSON object with a "task":

    measure   {"configs": [{"preset", "width", "height"}, ...], "frames", "warmup", "seed",
               "kernel_timing", "trace"}  -> {"numba": {...}, "runs": [...]}
    sweep     {"sweep": {...}}  (bench.sweep.run_sweep)  -> {"numba": {...}, "sweep": {...}}
    start     {"width", "height", "preset", "seed", "helper"}: time importing the renderer, building
              it and rendering the first frame of the flight (the JIT's cold compile or warm start,
              depending on the NUMBA_CACHE_DIR the parent set; with "helper", the game's compile
              helper starts first, as on the game's first run)  -> {"numba": {...}, "start": {...}}

The result goes to OUT.json. This module imports nothing heavy before the task starts, so the
start task's clock covers importing numpy, numba, softgfx and the game. On a first run the measure
task compiles first, beside the game's compile helper, and times frames once both are done
(`compile_first`).
"""
from __future__ import annotations

import time

_PROCESS_T0 = time.perf_counter()

import json  # noqa: E402
import os  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402


def numba_state() -> dict:
    """numba's thread count, its configured maximum and its threading layer (after a parallel run)."""
    import numba
    try:
        layer = numba.threading_layer()
    except ValueError:
        layer = None  # no parallel kernel ran yet
    return {"threads": numba.get_num_threads(), "max_threads": numba.config.NUMBA_NUM_THREADS,
            "threading_layer": layer, "cache_dir": os.environ.get("NUMBA_CACHE_DIR")}


HELPER_WAIT_S = 900.0


def compile_first(config: dict, seed, progress: bool = False) -> bool:
    """On a first run (kernels of the game's list missing from numba's cache): start the game's
    compile helper (game.kernel_signatures), compile this process's share by rendering the opening
    frames of `config` ({"preset", "width", "height"}), then wait for the helper, so that nothing
    compiles beside the timed frames. Returns whether a helper ran."""
    from game.kernel_signatures import start_compile_helper
    helper = start_compile_helper()
    if helper is None:
        return False
    if progress:
        print("bench: first run: compiling the kernels, with a second process (a minute or more)...",
              file=sys.stderr, flush=True)
    from game.render.frame import GameRenderer

    from .flight import benchmark_worlds, preset_options
    renderer = GameRenderer(int(config["width"]), int(config["height"]), **preset_options(config["preset"]))
    for _, world in benchmark_worlds(0, 3, seed):
        renderer.render(world)
    try:
        helper.wait(HELPER_WAIT_S)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.wait()
    return True


def task_measure(spec: dict) -> dict:
    from .measure import run_config
    if spec["configs"]:
        compile_first(spec["configs"][0], spec.get("seed"), spec.get("progress", False))
    runs = []
    for c in spec["configs"]:
        if spec.get("progress"):
            print(f"bench: {c['width']}x{c['height']}, {spec.get('threads', '?')} thread(s), {c['preset']}: "
                  f"{spec['warmup']} + {spec['frames']} frames", file=sys.stderr, flush=True)
        run = run_config(c["preset"], int(c["width"]), int(c["height"]), int(spec["frames"]), int(spec["warmup"]),
                         spec.get("seed"), kernel_timing=spec.get("kernel_timing", True),
                         keep_trace=spec.get("trace", False))
        run["numba"] = numba_state()
        runs.append(run)
    return {"numba": numba_state(), "runs": runs}


def task_sweep(spec: dict) -> dict:
    from .sweep import run_sweep
    progress = (lambda msg: print("bench: " + msg, file=sys.stderr, flush=True)) if spec.get("progress") else None
    result = run_sweep(**spec["sweep"], progress=progress)
    return {"numba": numba_state(), "sweep": result}


def task_start(spec: dict, t0: float) -> dict:
    """Import, build, first frame, timed from `t0` (this process's first line)."""
    t_import0 = time.perf_counter()
    from game.render.frame import GameRenderer
    from softgfx import jit

    from .flight import benchmark_worlds, preset_options
    t_import = time.perf_counter()
    needs_compile = len(jit.uncompiled())
    helper = None
    if spec.get("helper"):   # as the game's first start does (game.kernel_signatures)
        from game.kernel_signatures import start_compile_helper
        helper = start_compile_helper()
    renderer = GameRenderer(int(spec["width"]), int(spec["height"]), **preset_options(spec.get("preset", "full")))
    t_build = time.perf_counter()
    _, world = next(iter(benchmark_worlds(0, 1, spec.get("seed"))))
    t_world = time.perf_counter()
    renderer.render(world)
    t_frame = time.perf_counter()
    return {"numba": numba_state(), "start": {
        "before_import_s": t_import0 - t0,
        "import_s": t_import - t_import0,
        "build_renderer_s": t_build - t_import,
        "fly_to_first_frame_s": t_world - t_build,
        "first_frame_s": t_frame - t_world,
        "total_s": (t_frame - t0) - (t_world - t_build),
        "kernels_uncompiled_at_start": needs_compile,
        "kernels_registered": len(jit.registered_kernels()),
        "compile_helper": helper is not None,
        "width": int(spec["width"]), "height": int(spec["height"]),
    }}


def run_task(spec: dict, t0: float | None = None) -> dict:
    task = spec.get("task")
    if task == "measure":
        return task_measure(spec)
    if task == "sweep":
        return task_sweep(spec)
    if task == "start":
        return task_start(spec, _PROCESS_T0 if t0 is None else t0)
    raise ValueError(f"unknown worker task {task!r}")


class WorkerError(RuntimeError):
    """A worker subprocess failed; the message holds the end of its stderr."""


def package_root() -> str:
    """The directory holding the bench, softgfx and game packages (put on the worker's path)."""
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_in_subprocess(spec: dict, env: dict | None = None, timeout: float | None = None) -> tuple[dict, float]:
    """Run `spec` in a fresh `python -m bench.worker` with `env` added to this environment;
    returns (its result, the subprocess's wall time in seconds). Its stderr (progress, numba's
    compile notice, errors) passes through to ours. WorkerError if it fails."""
    import subprocess
    import tempfile
    full_env = dict(os.environ)
    root = package_root()
    full_env["PYTHONPATH"] = root + (os.pathsep + full_env["PYTHONPATH"] if full_env.get("PYTHONPATH") else "")
    full_env.update(env or {})
    with tempfile.TemporaryDirectory(prefix="bench-worker-") as tmp:
        spec_path, out_path = os.path.join(tmp, "spec.json"), os.path.join(tmp, "out.json")
        with open(spec_path, "w", encoding="utf-8") as f:
            json.dump(spec, f)
        t0 = time.perf_counter()
        try:
            proc = subprocess.run([sys.executable, "-m", "bench.worker", spec_path, out_path], env=full_env,
                                  cwd=root, stdout=subprocess.DEVNULL, timeout=timeout)
        except subprocess.TimeoutExpired as e:
            raise WorkerError(f"the {spec.get('task')} worker did not finish within {timeout:.0f} s") from e
        wall = time.perf_counter() - t0
        if proc.returncode != 0 or not os.path.exists(out_path):
            raise WorkerError(f"the {spec.get('task')} worker failed (exit status {proc.returncode}); "
                              f"its error output is above")
        with open(out_path, encoding="utf-8") as f:
            return json.load(f), wall


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m bench.worker SPEC.json OUT.json", file=sys.stderr)
        return 2
    with open(argv[0], encoding="utf-8") as f:
        spec = json.load(f)
    result = run_task(spec)
    with open(argv[1], "w", encoding="utf-8") as f:
        json.dump(result, f)
    return 0



def run_in_process_with_threads(spec: dict, threads: int) -> dict:
    """Run `spec` here after numba.set_num_threads(threads) (restored afterwards); ValueError if
    `threads` exceeds this process's NUMBA_NUM_THREADS."""
    import numba
    limit = numba.config.NUMBA_NUM_THREADS
    if threads > limit:
        raise ValueError(f"--in-process can use at most NUMBA_NUM_THREADS = {limit} threads, asked for {threads} "
                         f"(run without --in-process, or set NUMBA_NUM_THREADS)")
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        return run_task(spec)
    finally:
        numba.set_num_threads(before)


if __name__ == "__main__":
    sys.exit(main())
