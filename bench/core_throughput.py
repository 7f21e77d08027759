"""`python -m bench.core_throughput`: the softgfx core alone, on a 10k-triangle mesh at 1152x648.

A 100 x 50 grid of quads (10,000 triangles) covering the whole target, drawn with the passthrough
program (interpolated vertex colours), opaque. Prints the median draw time over the runs and the
triangles/s and pixels/s it implies. Run it with NUMBA_NUM_THREADS=1 and =2 to compare.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from softgfx.pipeline import Mesh, Pipeline
from softgfx.programs.basic import PASSTHROUGH
from softgfx.targets import Framebuffer


def grid_mesh(nx: int = 100, ny: int = 50, seed: int = 1) -> Mesh:
    xs, ys = np.meshgrid(np.linspace(-1, 1, nx + 1), np.linspace(-1, 1, ny + 1))
    attrs = np.zeros((xs.size, 8), np.float32)
    attrs[:, 0], attrs[:, 1], attrs[:, 3] = xs.ravel(), ys.ravel(), 1.0
    attrs[:, 4:8] = np.random.default_rng(seed).random((xs.size, 4))
    j, i = np.mgrid[0:ny, 0:nx]
    a = (j * (nx + 1) + i).ravel()
    idx = np.stack([np.stack([a, a + 1, a + nx + 1], 1), np.stack([a + nx + 1, a + 1, a + nx + 2], 1)], 1)
    return Mesh(attrs, idx.reshape(-1, 3))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.core_throughput", description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1152x648")
    ap.add_argument("--runs", type=int, default=30)
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.split("x"))
    mesh = grid_mesh()
    fb = Framebuffer.create(w, h, colors=1)
    pipe = Pipeline(tile_size=64)
    times = []
    for k in range(args.runs + 3):
        fb.clear()
        t0 = time.perf_counter()
        pipe.draw(fb, PASSTHROUGH, mesh)
        pipe.finish(fb)
        if k >= 3:
            times.append(time.perf_counter() - t0)
    t = float(np.median(times))
    import numba
    print(f"{mesh.triangle_count} triangles, {w}x{h}, {numba.config.NUMBA_NUM_THREADS} threads: median {t * 1e3:.2f} ms "
          f"-> {mesh.triangle_count / t / 1e6:.2f} M triangles/s, {w * h / t / 1e6:.1f} M pixels/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
