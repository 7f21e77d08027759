"""A compute-only numba kernel: what the machine's cores give, apart from anything softgfx does.

The bench times it after every measured frame, beside the frame, at the run's thread count. It
does floating-point arithmetic on registers only (a dependent multiply-add chain per item: no
memory traffic, no Python, no library call), in REFERENCE_ITEMS equal items split between the
threads, so that on t idle cores it runs t times as fast as on one. When it does not, the cores
were not all there for the run (a virtual machine's neighbours, another process): the thread
scaling table sets the renderer's speed-up beside this one.
"""
from __future__ import annotations

import time

import numpy as np
from numba import njit, prange

REFERENCE_ITEMS = 64     # a multiple of any thread count the bench uses, for equal shares
REFERENCE_ROUNDS = 4000  # multiply-adds per item: about 0.5 ms on one core of the machines here


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def _compute_only(start, rounds, out):
    for i in prange(start.shape[0]):
        x = start[i]
        for _ in range(rounds):
            x = x * 0.999 + 0.001   # converges to 1 (no denormals); each step waits for the last
        out[i] = x


_START = np.linspace(0.0, 0.5, REFERENCE_ITEMS)
_OUT = np.empty(REFERENCE_ITEMS)


def time_compute_reference() -> float:
    """ms of one call of the compute-only kernel (REFERENCE_ITEMS x REFERENCE_ROUNDS steps)."""
    t0 = time.perf_counter_ns()
    _compute_only(_START, REFERENCE_ROUNDS, _OUT)
    return (time.perf_counter_ns() - t0) / 1e6
