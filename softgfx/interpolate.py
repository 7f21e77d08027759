"""Perspective-correct interpolation of varyings at fragments.

For a fragment at pixel (x, y) of screen triangle s, the screen-space barycentrics are l_k = E_k / area
(E_k the exact integer edge functions); b_k ~ l_k / w_k, normalised, are perspective-correct. Per
triangle, `triangle_planes` turns that into three planes q_k(x, y) = l_k / w_k over pixel indices
(relative to the pixel at the triangle's first vertex, to keep the numbers small) and blends the
varyings at the triangle's three screen vertices (a clipped triangle's vertices are weighted mixes of
the source triangle's). Per fragment, `interpolate` then needs three plane evaluations and one
division. Everything is float64 and depends only on (x, y, s), so a fragment's values do not depend
on tiles or threads.

Besides the varyings, each fragment gets
- `frag_coord` = (x + 0.5, y + 0.5, window z, 1 / w_clip) like gl_FragCoord (w is the clip w);
- `uv_deriv` = (du/dx, dv/dx, du/dy, dv/dy) of the two varyings at `uv_slot`, computed analytically
  (the derivative of the perspective-correct interpolant), which the trilinear sampler needs.

The fragment kernels (those softgfx.shader writes) interpolate inside their own threads, a run of
fragments at a time: `plane_arrays` and `triangle_planes` for the draw, then `interpolated` for each
run just before it is shaded, so that the inputs are read back from cache rather than memory.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .jit import zero_fill

from .setup import HALF_PIXEL, SUBPIXEL


PLANE_CHUNK = 64  # triangles per parallel work item of triangle_planes
SERIAL_BELOW = 1024  # fragments: fewer are interpolated and shaded on one thread
PLANE_WIDTH = 14  # q0, q1, q2 (each: d/dx, d/dy, value at the origin pixel), z (the same), origin x, y


@njit(cache=True, error_model="numpy")
def triangle_planes(first, tx, ty, tz, tiw, tarea, twt, tsrc, indices, varyings, planes, tri_vary, need):
    """Per screen triangle s = first + j with need[j]: the planes of q_k = l_k / w_k and of window z
    over pixel indices, relative to the pixel at its first vertex, and its varyings at its three
    vertices (rows of triangles not needed are left as they are)."""
    nv = varyings.shape[1]
    for j in range(planes.shape[0]):
        if need[j] == 0:
            continue
        s = first + j
        inv_area = 1.0 / np.float64(tarea[s])
        ox = tx[s, 0] // SUBPIXEL
        oy = ty[s, 0] // SUBPIXEL
        px = ox * SUBPIXEL + HALF_PIXEL
        py = oy * SUBPIXEL + HALF_PIXEL
        za = 0.0
        zb = 0.0
        zc = 0.0
        for k in range(3):
            x1 = tx[s, (k + 1) % 3]
            y1 = ty[s, (k + 1) % 3]
            dx = tx[s, (k + 2) % 3] - x1
            dy = ty[s, (k + 2) % 3] - y1
            e_origin = dx * (py - y1) - dy * (px - x1)      # exact integers
            ea = np.float64(-dy * SUBPIXEL) * inv_area      # d l_k / d x
            eb = np.float64(dx * SUBPIXEL) * inv_area       # d l_k / d y
            ec = np.float64(e_origin) * inv_area            # l_k at the origin pixel
            planes[j, 3 * k] = ea * tiw[s, k]
            planes[j, 3 * k + 1] = eb * tiw[s, k]
            planes[j, 3 * k + 2] = ec * tiw[s, k]
            za += ea * tz[s, k]
            zb += eb * tz[s, k]
            zc += ec * tz[s, k]
        planes[j, 9] = za
        planes[j, 10] = zb
        planes[j, 11] = zc
        planes[j, 12] = np.float64(ox)
        planes[j, 13] = np.float64(oy)
        src = tsrc[s]
        v0 = indices[src, 0]
        v1 = indices[src, 1]
        v2 = indices[src, 2]
        for k in range(3):
            w0 = twt[s, k, 0]
            w1 = twt[s, k, 1]
            w2 = twt[s, k, 2]
            for c in range(nv):
                # (rounded to float32, the varyings' type, and kept as float64, the type they are
                # blended in: converted once a triangle rather than once a fragment)
                tri_vary[j, k, c] = np.float32(w0 * varyings[v0, c] + w1 * varyings[v1, c] + w2 * varyings[v2, c])


@njit(cache=True, error_model="numpy")
def interpolate(fx, fy, ftri, first, planes, tri_vary, uv_slot, frag_coord, out_vary, uv_deriv):
    """Fill frag_coord (F,4), out_vary (F,V) and uv_deriv (F,4) for fragments of one draw.

    `ftri[i] - first` indexes the draw's triangles in `planes` / `tri_vary` (see triangle_planes).
    The arrays are read through flat views with unsigned offsets (C-contiguous, as plane_arrays and
    interpolated make them): numba then adds no wraparound test to each access, and LLVM
    vectorises the varyings' loop.
    """
    nv = tri_vary.shape[2]
    unv = np.uint64(nv)
    pl = planes.reshape(planes.size)
    tv = tri_vary.reshape(tri_vary.size)
    ov = out_vary.reshape(out_vary.size)
    fc = frag_coord.reshape(frag_coord.size)
    dv = uv_deriv.reshape(uv_deriv.size)
    for n in range(fx.shape[0]):
        i = np.uint64(n)
        j = np.uint64(ftri[i] - first)
        p = j * np.uint64(PLANE_WIDTH)
        x = np.float64(fx[i]) - pl[p + np.uint64(12)]
        y = np.float64(fy[i]) - pl[p + np.uint64(13)]
        q0 = pl[p] * x + pl[p + np.uint64(1)] * y + pl[p + np.uint64(2)]
        q1 = pl[p + np.uint64(3)] * x + pl[p + np.uint64(4)] * y + pl[p + np.uint64(5)]
        q2 = pl[p + np.uint64(6)] * x + pl[p + np.uint64(7)] * y + pl[p + np.uint64(8)]
        qs = q0 + q1 + q2
        inv_qs = 1.0 / qs
        b0 = q0 * inv_qs
        b1 = q1 * inv_qs
        b2 = q2 * inv_qs
        o = i * unv
        t0 = j * np.uint64(3) * unv   # the triangle's varyings at its vertices 0, 1, 2
        t1 = t0 + unv
        t2 = t1 + unv
        for c in range(nv):
            k = np.uint64(c)
            ov[o + k] = np.float32(b0 * tv[t0 + k] + b1 * tv[t1 + k] + b2 * tv[t2 + k])
        f = i * np.uint64(4)
        fc[f] = np.float32(fx[i] + 0.5)
        fc[f + np.uint64(1)] = np.float32(fy[i] + 0.5)
        z = pl[p + np.uint64(9)] * x + pl[p + np.uint64(10)] * y + pl[p + np.uint64(11)]
        fc[f + np.uint64(2)] = np.float32(min(max(z, 0.0), 1.0))
        fc[f + np.uint64(3)] = np.float32(qs)
        if uv_slot >= 0:
            # q_k is linear in x and y: d b_k / dx = (dq_k/dx - b_k * dqs/dx) / qs.
            dsx = pl[p] + pl[p + np.uint64(3)] + pl[p + np.uint64(6)]
            dsy = pl[p + np.uint64(1)] + pl[p + np.uint64(4)] + pl[p + np.uint64(7)]
            db0x = (pl[p] - b0 * dsx) * inv_qs
            db1x = (pl[p + np.uint64(3)] - b1 * dsx) * inv_qs
            db2x = (pl[p + np.uint64(6)] - b2 * dsx) * inv_qs
            db0y = (pl[p + np.uint64(1)] - b0 * dsy) * inv_qs
            db1y = (pl[p + np.uint64(4)] - b1 * dsy) * inv_qs
            db2y = (pl[p + np.uint64(7)] - b2 * dsy) * inv_qs
            for axis in range(2):
                k = np.uint64(uv_slot + axis)
                s0 = tv[t0 + k]
                s1 = tv[t1 + k]
                s2 = tv[t2 + k]
                dv[f + np.uint64(axis)] = np.float32(db0x * s0 + db1x * s1 + db2x * s2)
                dv[f + np.uint64(2 + axis)] = np.float32(db0y * s0 + db1y * s1 + db2y * s2)
        else:
            for c in range(4):
                dv[f + np.uint64(c)] = np.float32(0.0)


@njit(cache=True, error_model="numpy")
def interpolated(fx, fy, ftri, first, planes, tri_vary, uv_slot):
    """`interpolate` into new arrays: (frag_coord (F, 4), varyings (F, V), uv_deriv (F, 4))."""
    n = fx.shape[0]
    frag_coord = np.empty((n, 4), np.float32)
    vary = np.empty((n, tri_vary.shape[2]), np.float32)
    deriv = np.empty((n, 4), np.float32)
    interpolate(fx, fy, ftri, first, planes, tri_vary, uv_slot, frag_coord, vary, deriv)
    return frag_coord, vary, deriv


@njit(cache=True, error_model="numpy")
def plane_arrays(ftri, first, count, nv):
    """(need, planes, tri_vary) for `triangle_planes` of a draw's `count` triangles: need[j] = 1 for
    the triangles that own a fragment (a bust of 13,000 triangles shows a few hundred of them);
    tri_vary holds float32 values as float64 (see triangle_planes)."""
    need = np.empty(count, np.uint8)
    zero_fill(need)
    for i in range(ftri.shape[0]):
        need[ftri[i] - first] = 1
    return need, np.empty((count, PLANE_WIDTH), np.float64), np.empty((count, 3, nv), np.float64)
