"""Perspective-correct interpolation of varyings at fragments.

For a fragment at pixel (x, y) of screen triangle s, the exact integer edge functions give the
screen-space barycentrics l_k = E_k / area; dividing by w (b_k ~ l_k / w_k, normalised) makes them
perspective-correct; the screen vertices' weights over the source triangle turn them into barycentrics
of the source triangle's three vertices, whose varyings are blended. Everything is float64 and depends
only on (x, y, s), so a fragment's values do not depend on tiles or threads.

Besides the varyings, each fragment gets
- `frag_coord` = (x + 0.5, y + 0.5, window z, 1 / w_clip) like gl_FragCoord (w is the clip w);
- `uv_deriv` = (du/dx, dv/dx, du/dy, dv/dy) of the two varyings at `uv_slot`, computed analytically
  (the derivative of the perspective-correct interpolant), which the trilinear sampler needs.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .jit import kernel

from .raster import edge_at
from .setup import HALF_PIXEL, SUBPIXEL


@kernel(parallel=True)
def interpolate(fx, fy, ftri, tri_offset, tx, ty, tz, tiw, tarea, twt, tsrc, indices, varyings, uv_slot,
                frag_coord, out_vary, uv_deriv):
    """Fill frag_coord (F,4), out_vary (F,V) and uv_deriv (F,4) for fragments of one draw.

    `ftri[i] - tri_offset` indexes this draw's screen triangles' source triangle in `indices`.
    """
    nv = varyings.shape[1]
    for i in prange(fx.shape[0]):
        s = ftri[i]
        px = np.int64(fx[i]) * SUBPIXEL + HALF_PIXEL
        py = np.int64(fy[i]) * SUBPIXEL + HALF_PIXEL
        inv_area = 1.0 / np.float64(tarea[s])
        e0 = edge_at(tx, ty, s, 0, px, py)
        e1 = edge_at(tx, ty, s, 1, px, py)
        e2 = edge_at(tx, ty, s, 2, px, py)
        l0 = np.float64(e0) * inv_area
        l1 = np.float64(e1) * inv_area
        l2 = np.float64(e2) * inv_area
        q0 = l0 * tiw[s, 0]
        q1 = l1 * tiw[s, 1]
        q2 = l2 * tiw[s, 2]
        qs = q0 + q1 + q2
        inv_qs = 1.0 / qs
        b0 = q0 * inv_qs
        b1 = q1 * inv_qs
        b2 = q2 * inv_qs
        # Source-triangle barycentrics.
        B0 = b0 * twt[s, 0, 0] + b1 * twt[s, 1, 0] + b2 * twt[s, 2, 0]
        B1 = b0 * twt[s, 0, 1] + b1 * twt[s, 1, 1] + b2 * twt[s, 2, 1]
        B2 = b0 * twt[s, 0, 2] + b1 * twt[s, 1, 2] + b2 * twt[s, 2, 2]
        src = tsrc[s]
        v0 = indices[src, 0]
        v1 = indices[src, 1]
        v2 = indices[src, 2]
        for c in range(nv):
            out_vary[i, c] = np.float32(B0 * varyings[v0, c] + B1 * varyings[v1, c] + B2 * varyings[v2, c])
        frag_coord[i, 0] = np.float32(fx[i] + 0.5)
        frag_coord[i, 1] = np.float32(fy[i] + 0.5)
        z = (l0 * tz[s, 0] + l1 * tz[s, 1] + l2 * tz[s, 2])
        frag_coord[i, 2] = np.float32(min(max(z, 0.0), 1.0))
        frag_coord[i, 3] = np.float32(qs)
        if uv_slot >= 0:
            # d l_k / dx and d l_k / dy from the edge steps; then the quotient rule for b_k.
            dl0x = -np.float64(ty[s, 2] - ty[s, 1]) * SUBPIXEL * inv_area
            dl1x = -np.float64(ty[s, 0] - ty[s, 2]) * SUBPIXEL * inv_area
            dl2x = -np.float64(ty[s, 1] - ty[s, 0]) * SUBPIXEL * inv_area
            dl0y = np.float64(tx[s, 2] - tx[s, 1]) * SUBPIXEL * inv_area
            dl1y = np.float64(tx[s, 0] - tx[s, 2]) * SUBPIXEL * inv_area
            dl2y = np.float64(tx[s, 1] - tx[s, 0]) * SUBPIXEL * inv_area
            dq0x = dl0x * tiw[s, 0]
            dq1x = dl1x * tiw[s, 1]
            dq2x = dl2x * tiw[s, 2]
            dq0y = dl0y * tiw[s, 0]
            dq1y = dl1y * tiw[s, 1]
            dq2y = dl2y * tiw[s, 2]
            dsx = dq0x + dq1x + dq2x
            dsy = dq0y + dq1y + dq2y
            db0x = (dq0x - b0 * dsx) * inv_qs
            db1x = (dq1x - b1 * dsx) * inv_qs
            db2x = (dq2x - b2 * dsx) * inv_qs
            db0y = (dq0y - b0 * dsy) * inv_qs
            db1y = (dq1y - b1 * dsy) * inv_qs
            db2y = (dq2y - b2 * dsy) * inv_qs
            for axis in range(2):
                c = uv_slot + axis
                a0 = varyings[v0, c]
                a1 = varyings[v1, c]
                a2 = varyings[v2, c]
                # Value at each screen vertex (over the source triangle), then the derivatives.
                s0 = twt[s, 0, 0] * a0 + twt[s, 0, 1] * a1 + twt[s, 0, 2] * a2
                s1 = twt[s, 1, 0] * a0 + twt[s, 1, 1] * a1 + twt[s, 1, 2] * a2
                s2 = twt[s, 2, 0] * a0 + twt[s, 2, 1] * a1 + twt[s, 2, 2] * a2
                uv_deriv[i, axis] = np.float32(db0x * s0 + db1x * s1 + db2x * s2)
                uv_deriv[i, 2 + axis] = np.float32(db0y * s0 + db1y * s1 + db2y * s2)
        else:
            for c in range(4):
                uv_deriv[i, c] = np.float32(0.0)
