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

from softgfx.jit import inlined
from softgfx.noise import pnoise3
from softgfx.shader import shader_program
from softgfx.shading import F0, F1, dot3, fract, mat3_mul, mat4_mul, normalize3, powf, saturate, smoothstep, step

from ..scene import (HOLO_ALPHA, HOLO_BAR_DISTANCE, HOLO_BLOOM, HOLO_GLITCH_INTENSITY, HOLO_GLITCH_SPEED,
                     HOLO_GLOW_DISTANCE, HOLO_GLOW_SPEED, HOLO_MAIN_COLOR, HOLO_RIM_COLOR, HOLO_RIM_POWER)

UNIFORMS = [("view_projection", 16), ("model", 16), ("normal_matrix", 9), ("eye", 3), ("time", 1),
            ("flicker_scale", 1), ("flicker_min", 1)]

f32 = np.float32
GLITCH_SPEED, GLITCH_INTENSITY = f32(HOLO_GLITCH_SPEED), f32(HOLO_GLITCH_INTENSITY)
BAR_DISTANCE, ALPHA, RIM_POWER = f32(HOLO_BAR_DISTANCE), f32(HOLO_ALPHA), f32(HOLO_RIM_POWER)
GLOW_SPEED, GLOW_DISTANCE, BLOOM = f32(HOLO_GLOW_SPEED), f32(HOLO_GLOW_DISTANCE), f32(HOLO_BLOOM)
RIM = (f32(HOLO_RIM_COLOR[0]), f32(HOLO_RIM_COLOR[1]), f32(HOLO_RIM_COLOR[2]))
MAIN = (f32(HOLO_MAIN_COLOR[0]), f32(HOLO_MAIN_COLOR[1]), f32(HOLO_MAIN_COLOR[2]))
BAR_WEIGHT_H, BAR_WEIGHT_V = f32(0.65), f32(0.1)
SCAN_A, SCAN_B, SCAN_OFFSET = f32(-0.95), f32(0.4), f32(0.5)
SCAN_MIX, ALPHA_GAIN, HUNDREDTH = f32(0.35), f32(4.0), f32(0.01)


@inlined
def glitch_offset(t, local_y):
    s = math.sin(t)
    sign = F1 if s > F0 else (-F1 if s < F0 else F0)
    return (sign * GLITCH_INTENSITY * step(f32(0.5), f32(math.sin(f32(2.0) * t + local_y)))
            * step(f32(0.99), f32(math.sin(f32(0.55) * t * GLITCH_SPEED))))


def vertex(position, normal, u):
    x, y, z = position
    w = mat4_mul(u.model, 0, x, y, z, F1)
    wx = w[0] + glitch_offset(u.time, y)
    n = mat3_mul(u.normal_matrix, 0, normal[0], normal[1], normal[2])
    return mat4_mul(u.view_projection, 0, wx, w[1], w[2], F1), (wx, w[1], w[2]), n


def fragment(world, world_normal, u):
    t = u.time
    scale = u.flicker_scale
    lo = u.flicker_min
    wx, wy, wz = world
    n = normalize3(world_normal)
    v = normalize3((u.eye[0] - wx, u.eye[1] - wy, u.eye[2] - wz))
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
    r = MAIN[0] + RIM[0] * rim_p + SCAN_MIX * scan * MAIN[0]
    g = MAIN[1] + RIM[1] * rim_p + SCAN_MIX * scan * MAIN[1]
    b = MAIN[2] + RIM[2] * rim_p + SCAN_MIX * scan * MAIN[2]
    return (r, g, b, alpha), (BLOOM * r, BLOOM * g, BLOOM * b, alpha)


PROGRAM = shader_program("hologram", vertex, fragment, uniforms=UNIFORMS,
                         varyings=[("world", 3), ("world_normal", 3)], outputs=2)
