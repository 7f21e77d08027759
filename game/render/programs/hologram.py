"""The hologram material (the bust and the score digits), after the original's shaders.

Vertex: the glitch shifts world x by sign(sin t) * intensity * step(0.5, sin(2t + local y)) *
step(0.99, sin(0.55 t * glitch speed)). Fragment: horizontal and vertical bars, rim light, the scan
bands and the Perlin flicker of the alpha; colour = main + rim colour * rim^p + 0.35 scan main,
alpha = 0.8 (bars + rim + scan) flicker 4 (clamped to [0, 1] here: the original's half-float target
kept out-of-range alphas, which blend to negative colours), bright = 0.35 colour.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from softgfx.jit import kernel
from softgfx.noise import pnoise3
from softgfx.pipeline import Program, uniform_offsets
from softgfx.shading import F0, F1, dot3, fract, mat3_mul, mat4_mul, normalize3, powf, saturate, smoothstep, step

from ..scene import (HOLO_ALPHA, HOLO_BAR_DISTANCE, HOLO_BLOOM, HOLO_GLITCH_INTENSITY, HOLO_GLITCH_SPEED,
                     HOLO_GLOW_DISTANCE, HOLO_GLOW_SPEED, HOLO_MAIN_COLOR, HOLO_RIM_COLOR, HOLO_RIM_POWER)

UNIFORMS = [("view_projection", 16), ("model", 16), ("normal_matrix", 9), ("eye", 3), ("time", 1),
            ("flicker_scale", 1), ("flicker_min", 1)]
U_VP, U_MODEL, U_NORMAL, U_EYE, U_TIME, U_FLICKER_SCALE, U_FLICKER_MIN = uniform_offsets(UNIFORMS)

f32 = np.float32
GLITCH_SPEED, GLITCH_INTENSITY = f32(HOLO_GLITCH_SPEED), f32(HOLO_GLITCH_INTENSITY)
BAR_DISTANCE, ALPHA, RIM_POWER = f32(HOLO_BAR_DISTANCE), f32(HOLO_ALPHA), f32(HOLO_RIM_POWER)
GLOW_SPEED, GLOW_DISTANCE, BLOOM = f32(HOLO_GLOW_SPEED), f32(HOLO_GLOW_DISTANCE), f32(HOLO_BLOOM)
RIM = (f32(HOLO_RIM_COLOR[0]), f32(HOLO_RIM_COLOR[1]), f32(HOLO_RIM_COLOR[2]))
MAIN = (f32(HOLO_MAIN_COLOR[0]), f32(HOLO_MAIN_COLOR[1]), f32(HOLO_MAIN_COLOR[2]))
BAR_WEIGHT_H, BAR_WEIGHT_V = f32(0.65), f32(0.1)
SCAN_A, SCAN_B, SCAN_OFFSET = f32(-0.95), f32(0.4), f32(0.5)
SCAN_MIX, ALPHA_GAIN, HUNDREDTH = f32(0.35), f32(4.0), f32(0.01)


@njit(cache=True, error_model="numpy", inline="always")
def glitch_offset(t, local_y):
    s = math.sin(t)
    sign = F1 if s > F0 else (-F1 if s < F0 else F0)
    return (sign * GLITCH_INTENSITY * step(f32(0.5), f32(math.sin(f32(2.0) * t + local_y)))
            * step(f32(0.99), f32(math.sin(f32(0.55) * t * GLITCH_SPEED))))


@kernel(parallel=True)
def vertex(attrs, u, clip, vary):
    t = u[U_TIME]
    for i in prange(attrs.shape[0]):
        x, y, z = attrs[i, 0], attrs[i, 1], attrs[i, 2]
        w = mat4_mul(u, U_MODEL, x, y, z, F1)
        wx = w[0] + glitch_offset(t, y)
        p = mat4_mul(u, U_VP, wx, w[1], w[2], F1)
        n = mat3_mul(u, U_NORMAL, attrs[i, 3], attrs[i, 4], attrs[i, 5])
        for c in range(4):
            clip[i, c] = p[c]
        vary[i, 0] = wx
        vary[i, 1] = w[1]
        vary[i, 2] = w[2]
        for c in range(3):
            vary[i, 3 + c] = n[c]


@kernel(parallel=True)
def fragment(frag_coord, vary, deriv, u, texels, infos, outs, keep):
    t = u[U_TIME]
    scale = u[U_FLICKER_SCALE]
    lo = u[U_FLICKER_MIN]
    for i in prange(vary.shape[0]):
        wx, wy, wz = vary[i, 0], vary[i, 1], vary[i, 2]
        n = normalize3((vary[i, 3], vary[i, 4], vary[i, 5]))
        v = normalize3((u[U_EYE] - wx, u[U_EYE + 1] - wy, u[U_EYE + 2] - wz))
        bars = (BAR_WEIGHT_H * smoothstep(fract(wy * BAR_DISTANCE), f32(0.2), f32(0.5))
                + BAR_WEIGHT_V * smoothstep(fract(wx * BAR_DISTANCE / f32(2.0)), f32(0.2), f32(0.5)))
        rim = F1 - saturate(dot3(v, n))
        rim_p = powf(rim, RIM_POWER)
        scan = (SCAN_A * fract(wy * GLOW_DISTANCE + t * GLOW_SPEED)
                + SCAN_B * fract((wy + SCAN_OFFSET) * GLOW_DISTANCE - t * GLOW_SPEED))
        noise = pnoise3(wx * scale, wy * scale, wz * scale, wx * HUNDREDTH, wy * HUNDREDTH, wz * HUNDREDTH)
        # clamp(noise, lo, 1); a NaN (a zero period) reads as the lower bound, as GPUs' max() does.
        flicker = lo if not (noise >= lo) else min(noise, F1)
        alpha = saturate(ALPHA * (bars + rim_p + scan) * flicker * ALPHA_GAIN)
        for c in range(3):
            col = MAIN[c] + RIM[c] * rim_p + SCAN_MIX * scan * MAIN[c]
            outs[0][i, c] = col
            if len(outs) > 1:
                outs[1][i, c] = BLOOM * col
        outs[0][i, 3] = alpha
        if len(outs) > 1:
            outs[1][i, 3] = alpha


PROGRAM = Program("hologram", vertex, fragment, varyings=6, uniforms=UNIFORMS, outputs=2)
