"""The asteroids' material: Blinn-Phong with a normal map, grey desaturation by r, the fake ambient
occlusion (albedo x 4 x noise, the displacement noise carried from the vertex stage), and the alpha
of the fade-in.

Attributes: the MeshData layout plus column 12 = the vertex's displacement noise (see
game.render.asteroid_shape). Textures: albedo, normal. Outputs: colour (alpha = fade-in), bright = 0.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from softgfx.jit import kernel
from softgfx.pipeline import Program, uniform_offsets
from softgfx.shading import F0, blinn_phong, decode_normal, mix, normalize3
from softgfx.texture import sample

from .lighting import lit_vertex, tbn_normal

UNIFORMS = [("mvp", 16), ("model", 16), ("normal_matrix", 9), ("light_dir", 3), ("eye", 3),
            ("light_ambient", 3), ("light_diffuse", 3), ("light_specular", 3), ("ka", 1), ("kd", 1), ("ks", 1),
            ("shininess", 1), ("desaturation", 1), ("alpha", 1)]
(U_MVP, U_MODEL, U_NORMAL, U_LIGHT_DIR, U_EYE, U_LA, U_LD, U_LS, U_KA, U_KD, U_KS, U_SHINE, U_DESAT,
 U_ALPHA) = uniform_offsets(UNIFORMS)

V_POS, V_NORMAL, V_UV, V_TANGENT, V_NOISE = 0, 3, 6, 8, 12
N_VARYINGS = 13
ATTR_NOISE = 12

LUMA = (np.float32(0.3), np.float32(0.59), np.float32(0.11))
AO_SCALE = np.float32(4.0)
AMBIENT_HALF = np.float32(0.5)


@kernel(parallel=True)
def vertex(attrs, u, clip, vary):
    for i in prange(attrs.shape[0]):
        lit_vertex(attrs, i, u, U_MVP, U_MODEL, U_NORMAL, clip, vary, V_POS, V_NORMAL, V_UV, V_TANGENT)
        vary[i, V_NOISE] = attrs[i, ATTR_NOISE]


@kernel(parallel=True)
def fragment(frag_coord, vary, deriv, u, texels, infos, outs, keep):
    light = normalize3((u[U_LIGHT_DIR], u[U_LIGHT_DIR + 1], u[U_LIGHT_DIR + 2]))
    r = u[U_DESAT]
    for i in prange(vary.shape[0]):
        s, t = vary[i, V_UV], vary[i, V_UV + 1]
        d0, d1, d2, d3 = deriv[i, 0], deriv[i, 1], deriv[i, 2], deriv[i, 3]
        tex = sample(texels[0], infos[0], s, t, d0, d1, d2, d3)
        nt = sample(texels[1], infos[1], s, t, d0, d1, d2, d3)
        _, n = tbn_normal(vary, i, V_NORMAL, V_TANGENT, decode_normal(nt[0], nt[1], nt[2]))
        v = normalize3((u[U_EYE] - vary[i, V_POS], u[U_EYE + 1] - vary[i, V_POS + 1],
                        u[U_EYE + 2] - vary[i, V_POS + 2]))
        diff, spec = blinn_phong(n, light, v, u[U_SHINE])
        grey = LUMA[0] * tex[0] + LUMA[1] * tex[1] + LUMA[2] * tex[2]
        ao = AO_SCALE * vary[i, V_NOISE]
        for c in range(3):
            albedo = mix(tex[c], grey, r) * ao
            ambient = u[U_LA + c] * u[U_KA] * AMBIENT_HALF * albedo
            diffuse = u[U_LD + c] * u[U_KD] * diff * albedo
            specular = u[U_LS + c] * u[U_KS] * spec
            outs[0][i, c] = ambient + diffuse + specular
        outs[0][i, 3] = u[U_ALPHA]
        if len(outs) > 1:
            for c in range(3):
                outs[1][i, c] = F0
            outs[1][i, 3] = u[U_ALPHA]


PROGRAM = Program("asteroid", vertex, fragment, varyings=N_VARYINGS, uniforms=UNIFORMS, outputs=2, uv_slot=V_UV,
                  textures=("albedo", "normal"), attributes=13)
