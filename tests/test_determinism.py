"""The same scene gives the same bytes: 1 or 2 threads, any tile size, any run."""
from __future__ import annotations

from conftest import digest, run_python

SCRIPT = r'''
import hashlib, sys
from softgfx.demo import render_demo
for tile in {tiles}:
    img = render_demo(96, 64, seed=3, tile_size=tile)
    print(tile, hashlib.sha256(img.tobytes()).hexdigest())
'''


def test_threads_and_tile_sizes_give_identical_bytes():
    outputs = []
    for threads in ("1", "2"):
        # 24: a tile that is not a power of two (binning divides instead of shifting)
        out = run_python(SCRIPT.format(tiles=(8, 24, 64)), env={"NUMBA_NUM_THREADS": threads})
        outputs.append(out)
    hashes = {line.split()[1] for out in outputs for line in out.strip().splitlines()}
    assert len(hashes) == 1, outputs


def test_repeated_renders_in_one_process_are_identical():
    from softgfx.demo import render_demo
    a = render_demo(96, 64, seed=5, tile_size=16)
    b = render_demo(96, 64, seed=5, tile_size=32)
    assert digest(a) == digest(b)
    assert digest(render_demo(96, 64, seed=6)) != digest(a)


def test_demo_golden(golden):
    from softgfx.demo import render_demo
    golden.check("demo_160x90_seed0", render_demo(160, 90, seed=0))
