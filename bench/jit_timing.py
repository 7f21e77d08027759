"""The JIT's cost at start-up: a cold compile and a warm start, each in a fresh subprocess.

    cold   NUMBA_CACHE_DIR is a new, empty temporary directory: every kernel the first frame
           needs is compiled (the asset cache, game.assets.cache, is left alone: that is not JIT)
    warm   the normal cache (softgfx keys it on a hash of the sources), already filled by the
           benchmark's own runs: kernels are loaded from disk. If it was empty (the sources just
           changed, or jit_timings runs on its own), a first start fills it and the second is the
           one reported, marked 'primed'
    cold + helper   cold, with the game's compile helper (softgfx.precompile, game.kernel_signatures)
           compiling the game's kernel list from its end in a second process, as the game's first
           start does: the first frame waits only for the kernels neither process has yet

Each reports, timed inside the subprocess from its first line: importing the renderer (numpy,
numba, softgfx, the game), building the GameRenderer, and rendering the first frame; plus the
subprocess's wall time (interpreter start and exit included). The compile time proper is the cold
first frame minus the warm first frame.
"""
from __future__ import annotations

import shutil
import tempfile

from .worker import run_in_subprocess

COLD_TIMEOUT_S = 1800.0
WARM_TIMEOUT_S = 600.0


def start_time(width: int, height: int, threads: int, *, cold: bool, preset: str = "full",
               seed: int | None = None, extra_env: dict | None = None, helper: bool = False) -> dict:
    """One start-up measurement (see the module docstring)."""
    env = {"NUMBA_NUM_THREADS": str(threads), **(extra_env or {})}
    if helper:
        env["SOFTGFX_COMPILE_HELPER"] = "1"
    tmp = tempfile.mkdtemp(prefix="bench-cold-numba-cache-") if cold else None
    try:
        if cold:
            env["NUMBA_CACHE_DIR"] = tmp
        spec = {"task": "start", "width": width, "height": height, "preset": preset, "seed": seed,
                "helper": helper}
        result, wall = run_in_subprocess(spec, env, COLD_TIMEOUT_S if cold else WARM_TIMEOUT_S)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    out = dict(result["start"])
    out["process_wall_s"] = wall
    out["threads"] = threads
    out["numba"] = result["numba"]
    out["cache"] = ("cold (empty temporary NUMBA_CACHE_DIR)" if cold else "warm") + (", compile helper" if helper else "")
    return out


def jit_timings(width: int, height: int, threads: int, *, preset: str = "full", seed: int | None = None,
                extra_env: dict | None = None) -> dict:
    """{'cold': ..., 'warm': ..., 'cold_helper': ..., 'compile_s': cold first frame - warm first frame,
    'compile_helper_s': the same with the compile helper}."""
    warm = start_time(width, height, threads, cold=False, preset=preset, seed=seed, extra_env=extra_env)
    warm["primed"] = False
    if warm["kernels_uncompiled_at_start"] * 2 > warm["kernels_registered"]:   # the cache was empty
        warm = start_time(width, height, threads, cold=False, preset=preset, seed=seed, extra_env=extra_env)
        warm["primed"] = True
    cold = start_time(width, height, threads, cold=True, preset=preset, seed=seed, extra_env=extra_env)
    helped = start_time(width, height, threads, cold=True, preset=preset, seed=seed, extra_env=extra_env,
                        helper=True)
    return {"cold": cold, "warm": warm, "cold_helper": helped,
            "compile_s": cold["first_frame_s"] - warm["first_frame_s"],
            "compile_helper_s": helped["first_frame_s"] - warm["first_frame_s"],
            "width": width, "height": height, "threads": threads, "preset": preset}
