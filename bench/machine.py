"""What the benchmark ran on, and how busy the machine was meanwhile.

`machine_info()` needs no numba import (versions are read from package metadata); the numba
threading layer is only known after a parallel kernel ran, so the workers report it.

`CpuLoad` measures how much CPU time *other* processes took during a run: the whole system's busy
time (Linux /proc/stat) minus this process's own CPU time, as a share of all cores over the wall
time. On a shared machine (other people running tests) it says how far to trust the figures.
"""
from __future__ import annotations

import os
import platform
import sys
import time
from importlib import metadata


# Environment variables that change how the kernels' threads behave (recorded with every run).
# OMP_WAIT_POLICY matters on a shared machine: with numba's OpenMP layer and another process
# busy on a core, threads spinning at the end of each parallel loop can make every kernel launch
# wait for a scheduler time slice; 'passive' makes them sleep instead.
THREADING_ENV = ("NUMBA_NUM_THREADS", "NUMBA_THREADING_LAYER", "OMP_WAIT_POLICY", "OMP_NUM_THREADS",
                 "GOMP_SPINCOUNT", "NUMBA_CACHE_DIR")


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, else platform.processor(), else 'unknown'."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def machine_info() -> dict:
    info = {
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "usable_cores": usable_cores(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "python": sys.version.split()[0],
        "python_implementation": platform.python_implementation(),
        "numpy": _version("numpy"),
        "numba": _version("numba"),
        "llvmlite": _version("llvmlite"),
        "numba_threading_layer": None,     # filled in from the workers
        "environment": {k: os.environ.get(k) for k in THREADING_ENV},
    }
    try:
        info["load_average"] = list(os.getloadavg())
    except (AttributeError, OSError):
        info["load_average"] = None
    return info


def _system_busy_seconds() -> float | None:
    """Seconds of CPU time all processes spent busy since boot (None where /proc/stat is missing)."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = f.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != "cpu":
        return None
    ticks = [int(v) for v in fields[1:]]
    idle = ticks[3] + (ticks[4] if len(ticks) > 4 else 0)        # idle + iowait
    busy = sum(ticks[:8]) - idle                                   # guest time is inside user
    return busy / os.sysconf("SC_CLK_TCK")


def _own_cpu_seconds() -> float:
    t = os.times()
    return t.user + t.system


class CpuLoad:
    """with CpuLoad() as load: ...; then load.result() -> {'wall_s', 'own_cpu_s', 'others_cpu_s',
    'others_share'} (others_share: other processes' CPU time / (cores x wall), None if unknown)."""

    def __enter__(self):
        self._wall = time.perf_counter()
        self._own = _own_cpu_seconds()
        self._busy = _system_busy_seconds()
        return self

    def __exit__(self, *exc):
        self._wall = time.perf_counter() - self._wall
        self._own = _own_cpu_seconds() - self._own
        end = _system_busy_seconds()
        self._busy = None if end is None or self._busy is None else end - self._busy
        return False

    def result(self) -> dict:
        out = {"wall_s": self._wall, "own_cpu_s": self._own, "others_cpu_s": None, "others_share": None}
        if self._busy is not None and self._wall > 0:
            others = max(0.0, self._busy - self._own)
            out["others_cpu_s"] = others
            out["others_share"] = others / (self._wall * (os.cpu_count() or 1))
        return out
