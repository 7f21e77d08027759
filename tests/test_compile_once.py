"""Each helper the kernels share is compiled once per process, not once per way it is called.

numba compiles a called function once per argument types, and a constant argument (`0`, `True`)
has a type of its own (a literal), different from the variable's that another call site passes:
the helper is then compiled again, seconds each for the big ones (a program's row loop holds its
inlined shaders). (The raster's and the binning's tile loops are the exception, on purpose: a
constant flag there drops a branch from the hot loop; see docs/ARCHITECTURE.md.) The script below fills an empty cache in a fresh process: the orbit scene (a
shadow pass, normal-mapped and shadowed draws through the visibility buffer), a blended draw
(the forward raster) and the post chain (FXAA, bloom), then prints how many signatures each
shared helper was compiled for. (Loaded from a filled cache, helpers compile nothing: hence
the empty one.)
"""
from __future__ import annotations

import tempfile

import pytest

from conftest import run_python

SCRIPT = r'''
import importlib
import numpy as np
from softgfx import texture
from softgfx.orbit import OrbitScene
from softgfx.pipeline import DrawState, Mesh
from softgfx.post import PostChain, fxaa
from softgfx.programs.basic import PASSTHROUGH
from softgfx.programs.lit_mapped import PROGRAM as LIT

scene = OrbitScene(64, 48)
fb = scene.frame(0)
quad = np.array([[-1, -1, 0, 1, 1, 0, 0, 0.5], [1, -1, 0, 1, 0, 1, 0, 0.5], [0, 1, 0, 1, 0, 0, 1, 0.5]], np.float32)
scene.pipe.draw(fb, PASSTHROUGH, Mesh(quad, np.array([[0, 1, 2]], np.int32)),
                state=DrawState(blend="alpha", depth_write=False, cull="none"))
post = PostChain(48, 64, bloom_levels=0, incremental=False)
post.run(fb.colors[0], fb.colors[1], None, None, 0.0, np.empty((48, 64, 3), np.uint8))
rows = [importlib.import_module(p.fragment.py_func.__module__)._fragment_rows for p in (LIT, PASSTHROUGH)]
for name, f in [("texture.texel_fetch", texture.texel_fetch), ("texture.sample_lod", texture.sample_lod),
                ("texture.mip_lods", texture.mip_lods),
                ("fxaa._walk_rows", fxaa._walk_rows), ("fxaa._walk_cols", fxaa._walk_cols),
                ("lit mapped rows", rows[0]), ("passthrough rows", rows[1])]:
    print(name, len(f.signatures))
'''


@pytest.mark.slow
def test_shared_helpers_compile_for_one_signature():
    with tempfile.TemporaryDirectory() as cache:
        out = run_python(SCRIPT, env={"NUMBA_CACHE_DIR": cache}, timeout=1800)
    counts = dict(line.rsplit(" ", 1) for line in out.strip().splitlines() if line[-1:].isdigit())
    assert len(counts) == 7, out
    assert all(n == "1" for n in counts.values()), counts
