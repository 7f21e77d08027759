"""Kernels that measure the machine's cores, apart from anything softgfx does.

Two kinds of work, timed after every measured frame beside the frame at the run's thread count,
in REFERENCE_ITEMS equal items split between the threads, register arithmetic only (no memory
traffic, no Python, no library call):

- latency-bound (`time_compute_reference`): one dependent floating-point multiply-add chain per
  item, each step waiting for the last. It leaves a core's execution units mostly idle, so two
  threads run it twice as fast whether they have a core each or share one (two hardware threads
  of one core, SMT). When it does not scale, the cores were not all there for the run (a virtual
  machine's neighbours, another process).
- throughput-bound (`time_throughput_reference`): four independent integer chains per item,
  enough work each cycle to keep a core's integer units busy. Two threads on two cores run it
  twice as fast; two hardware threads of one core share those units and gain much less. This is
  the ceiling for kernels that, like a renderer's, are limited by how much a core can issue.

The pair tells apart two cores and two hardware threads of one core: with a core each, both
speed-ups are about 2x at 2 threads; on one core the throughput-bound one falls well behind.
"""
from __future__ import annotations

import time

import numpy as np
from numba import njit, prange

REFERENCE_ITEMS = 64     # a multiple of any thread count the bench uses, for equal shares
REFERENCE_ROUNDS = 4000  # multiply-adds per item: about 0.5 ms on one core of the machines here
THROUGHPUT_ROUNDS = 5500  # steps of the four chains per item: about 0.5 ms on one core here


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def _compute_only(start, rounds, out):
    for i in prange(start.shape[0]):
        x = start[i]
        for _ in range(rounds):
            x = x * 0.999 + 0.001   # converges to 1 (no denormals); each step waits for the last
        out[i] = x


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def _throughput_only(seeds, rounds, out):
    k = np.uint64(0x9E3779B97F4A7C15)
    s3, s7, s11 = np.uint64(3), np.uint64(7), np.uint64(11)
    for i in prange(seeds.shape[0]):
        a = seeds[i]
        b = a ^ k
        c = a + k
        d = a * s3
        for j in range(rounds):
            u = np.uint64(j)
            # four chains that do not wait for each other (uint64 throughout: no float conversion)
            a = (a + u) ^ (a >> s7)
            b = (b ^ u) + (b << s3)
            c = (c + k) ^ (c >> s11)
            d = (d * s3) ^ u
        out[i] = a ^ b ^ c ^ d


_START = np.linspace(0.0, 0.5, REFERENCE_ITEMS)
_OUT = np.empty(REFERENCE_ITEMS)
_SEEDS = np.arange(1, REFERENCE_ITEMS + 1, dtype=np.uint64)
_OUT_U = np.empty(REFERENCE_ITEMS, np.uint64)


def time_compute_reference() -> float:
    """ms of one call of the latency-bound kernel (REFERENCE_ITEMS x REFERENCE_ROUNDS steps)."""
    t0 = time.perf_counter_ns()
    _compute_only(_START, REFERENCE_ROUNDS, _OUT)
    return (time.perf_counter_ns() - t0) / 1e6


def time_throughput_reference() -> float:
    """ms of one call of the throughput-bound kernel (REFERENCE_ITEMS x THROUGHPUT_ROUNDS steps)."""
    t0 = time.perf_counter_ns()
    _throughput_only(_SEEDS, THROUGHPUT_ROUNDS, _OUT_U)
    return (time.perf_counter_ns() - t0) / 1e6
