"""Two tiny programs for tests and examples, and the depth-only program of shadow passes.

PASSTHROUGH: attributes are (clip x, y, z, w, r, g, b, a); the colour is interpolated and written to
every bound colour target.
SOLID: MeshData attributes, uniforms `mvp` (4x4) and `color` (4); writes `color` to every output.
DEPTH_ONLY: MeshData attributes, uniform `mvp`; writes depth only.
"""
from __future__ import annotations

from ..shader import shader_program
from ..shading import F1, mat4_mul


def passthrough_vertex(clip, color):
    return clip, color


def passthrough_fragment(color):
    return color, color, color, color


PASSTHROUGH = shader_program("passthrough", passthrough_vertex, passthrough_fragment,
                             attributes=[("clip", 4), ("color", 4)], varyings=[("color", 4)], outputs=4)


def solid_vertex(position, u):
    return mat4_mul(u.mvp, 0, position[0], position[1], position[2], F1)


def solid_fragment(u):
    return u.color, u.color, u.color, u.color


SOLID = shader_program("solid", solid_vertex, solid_fragment, uniforms=[("mvp", 16), ("color", 4)],
                       attributes=[("position", 3)], outputs=4)

DEPTH_ONLY = shader_program("depth only", solid_vertex, None, uniforms=[("mvp", 16)], attributes=[("position", 3)])
