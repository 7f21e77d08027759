"""Two tiny programs for tests and examples.

PASSTHROUGH: attributes are (clip x, y, z, w, r, g, b, a); the colour is interpolated and written to
every bound colour target.
SOLID: MeshData attributes, uniforms `mvp` (4x4) and `color` (4); writes `color` to every output.
"""
from __future__ import annotations

from numba import prange

from ..jit import kernel

from ..pipeline import Program
from ..shading import F1, mat4_mul


@kernel(parallel=True)
def passthrough_vertex(attrs, u, clip, vary):
    for i in prange(attrs.shape[0]):
        for c in range(4):
            clip[i, c] = attrs[i, c]
            vary[i, c] = attrs[i, 4 + c]


@kernel(parallel=True)
def passthrough_fragment(frag_coord, vary, deriv, u, texels, infos, outs, keep):
    for i in prange(vary.shape[0]):
        for o in range(len(outs)):
            for c in range(4):
                outs[o][i, c] = vary[i, c]


PASSTHROUGH = Program("passthrough", passthrough_vertex, passthrough_fragment, varyings=4, attributes=8, outputs=4)


@kernel(parallel=True)
def solid_vertex(attrs, u, clip, vary):
    for i in prange(attrs.shape[0]):
        p = mat4_mul(u, 0, attrs[i, 0], attrs[i, 1], attrs[i, 2], F1)
        for c in range(4):
            clip[i, c] = p[c]


@kernel(parallel=True)
def solid_fragment(frag_coord, vary, deriv, u, texels, infos, outs, keep):
    for i in prange(vary.shape[0]):
        for o in range(len(outs)):
            for c in range(4):
                outs[o][i, c] = u[16 + c]


SOLID = Program("solid", solid_vertex, solid_fragment, varyings=0, uniforms=[("mvp", 16), ("color", 4)],
                attributes=3, outputs=4)

# Depth only: solid_vertex reads nothing but the mvp.
DEPTH_ONLY = Program("depth only", solid_vertex, None, varyings=0, uniforms=[("mvp", 16)],
                     attributes=3)
