"""Blinn-Phong lit, textured surfaces under one directional light (the README's example program).

Uniforms: mvp, model (4x4), normal_matrix (3x3), light_dir (3, toward the light), eye (3, world),
light_color (3), ambient, diffuse, specular, shininess. Texture: albedo (trilinear).
Outputs: 0 = lit colour, 1 (if the framebuffer has it) = black (nothing here glows).
"""
from __future__ import annotations

import numpy as np
from numba import prange

from ..jit import kernel

from ..pipeline import Program, uniform_offsets
from ..shading import F0, F1, blinn_phong, mat3_mul, mat4_mul, normalize3
from ..texture import sample

UNIFORMS = [("mvp", 16), ("model", 16), ("normal_matrix", 9), ("light_dir", 3), ("eye", 3), ("light_color", 3),
            ("ambient", 1), ("diffuse", 1), ("specular", 1), ("shininess", 1)]
U_MVP, U_MODEL, U_NORMAL, U_LIGHT, U_EYE, U_LCOL, U_KA, U_KD, U_KS, U_SHINE = uniform_offsets(UNIFORMS)


@kernel(parallel=True)
def vertex(attrs, u, clip, vary):
    for i in prange(attrs.shape[0]):
        x, y, z = attrs[i, 0], attrs[i, 1], attrs[i, 2]
        p = mat4_mul(u, U_MVP, x, y, z, F1)
        w = mat4_mul(u, U_MODEL, x, y, z, F1)
        n = mat3_mul(u, U_NORMAL, attrs[i, 3], attrs[i, 4], attrs[i, 5])
        for c in range(4):
            clip[i, c] = p[c]
        for c in range(3):
            vary[i, c] = w[c]
            vary[i, 3 + c] = n[c]
        vary[i, 6] = attrs[i, 6]
        vary[i, 7] = attrs[i, 7]


@kernel(parallel=True)
def fragment(frag_coord, vary, deriv, u, texels, infos, outs, keep):
    light = normalize3((u[U_LIGHT], u[U_LIGHT + 1], u[U_LIGHT + 2]))
    for i in prange(vary.shape[0]):
        n = normalize3((vary[i, 3], vary[i, 4], vary[i, 5]))
        v = normalize3((u[U_EYE] - vary[i, 0], u[U_EYE + 1] - vary[i, 1], u[U_EYE + 2] - vary[i, 2]))
        alb = sample(texels[0], infos[0], vary[i, 6], vary[i, 7], deriv[i, 0], deriv[i, 1], deriv[i, 2], deriv[i, 3])
        diff, spec = blinn_phong(n, light, v, u[U_SHINE])
        for c in range(3):
            lc = u[U_LCOL + c]
            outs[0][i, c] = alb[c] * lc * (u[U_KA] + u[U_KD] * diff) + lc * u[U_KS] * spec
        outs[0][i, 3] = F1
        if len(outs) > 1:
            for c in range(4):
                outs[1][i, c] = F0


PROGRAM = Program("lit textured", vertex, fragment, varyings=8, outputs=2, uv_slot=6, textures=("albedo",),
                  uniforms=UNIFORMS)


def uniforms(model, view, projection, eye, light_dir, light_color=(1.0, 1.0, 1.0), ambient=0.25, diffuse=0.8,
             specular=0.4, shininess=32.0) -> dict:
    """The uniform dict for `PROGRAM` from the usual matrices."""
    from ..transform import compose, normal_matrix
    model = np.asarray(model, np.float32)
    return {"mvp": compose(projection, view, model), "model": model, "normal_matrix": normal_matrix(model),
            "light_dir": light_dir, "eye": eye, "light_color": light_color, "ambient": ambient,
            "diffuse": diffuse, "specular": specular, "shininess": shininess}
