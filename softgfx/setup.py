"""Primitive assembly and triangle setup: clip-space triangles in, screen triangles out.

For every indexed triangle of a draw:
1. drop it if a position is NaN/Inf or if all three vertices are outside one clip plane;
2. clip it (Sutherland-Hodgman, in float64) against the near and far planes, a guard band in x and y
   (so window coordinates stay within +-2^15 pixels and 8-bit fixed point never overflows int64), and
   w > 0;
3. fan the clipped polygon into triangles, project them, snap them to 1/256 pixel, compute the doubled
   signed area in exact integers, cull by facing (counter-clockwise is front, window y pointing up as in
   GL), drop zero-area triangles and those covering no pixel centre;
4. store what rasterization and interpolation need: snapped vertices, window z, 1/w, the fill-rule
   bias of each edge, the pixel bounding box, and for each screen vertex its weights over the
   original triangle's three vertices (so varyings are interpolated from the original vertices).

Intersections are always computed from the inside vertex toward the outside one, so two triangles
sharing an edge produce bit-identical clipped vertices and stay watertight.

The work is done in two parallel passes over triangles (count, then emit at prefix-sum offsets):
the output order is the submission order regardless of thread count.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from .jit import allocating, inlined, kernel, refcount_free, zero_fill
from .work_order import spread_stride

SUBPIXEL_BITS = 8
SUBPIXEL = 1 << SUBPIXEL_BITS
HALF_PIXEL = SUBPIXEL // 2
GUARD_BAND_PIXELS = 32768.0  # window coordinates are kept within (-GUARD_BAND_PIXELS, GUARD_BAND_PIXELS]
MAX_VIEWPORT = 16384
MAX_POLY = 12
CHUNK = 128          # the parallel passes take the triangles CHUNK at a time, in a spread order

CULL_NONE, CULL_BACK, CULL_FRONT = 0, 1, 2

# Per input triangle status (work counts for the profiler).
ST_DRAWN, ST_CLIPPED, ST_INVALID, ST_OUTSIDE, ST_CULLED, ST_EMPTY = 0, 1, 2, 3, 4, 5
STATUS_NAMES = ("drawn", "clipped", "invalid", "outside", "culled", "empty")

N_PLANES = 7
CODE_INVALID = 1 << N_PLANES  # a vertex outcode bit: a coordinate is NaN or Inf
W_EPSILON = 1e-20


class ScreenTris:
    """Struct-of-arrays of screen triangles (see the module docstring for what each field is).

    The triangles of one draw set up in a batch are a view of the batch's arrays (`base`, from
    `start`), so that the draws of a batch that stay together are joined again without copying."""

    FIELDS = ("x", "y", "z", "inv_w", "area", "bias", "weights", "source", "box", "front")
    __slots__ = FIELDS + ("count", "base", "start")

    def __init__(self, n: int):
        self.count = n
        self.base, self.start = None, 0
        self.x = np.empty((n, 3), np.int64)
        self.y = np.empty((n, 3), np.int64)
        self.z = np.empty((n, 3), np.float64)
        self.inv_w = np.empty((n, 3), np.float64)
        self.area = np.empty(n, np.int64)
        self.bias = np.empty((n, 3), np.int64)
        self.weights = np.empty((n, 3, 3), np.float64)
        self.source = np.empty(n, np.int32)
        self.box = np.empty((n, 4), np.int32)
        self.front = np.empty(n, np.bool_)

    @classmethod
    def from_arrays(cls, x, y, z, inv_w, area, bias, weights, source, box, front) -> "ScreenTris":
        out = cls.__new__(cls)
        out.count = area.shape[0]
        out.base, out.start = None, 0
        out.x, out.y, out.z, out.inv_w, out.area = x, y, z, inv_w, area
        out.bias, out.weights, out.source, out.box, out.front = bias, weights, source, box, front
        return out

    def view(self, a: int, b: int) -> "ScreenTris":
        """Triangles a..b (end-exclusive) of these, sharing their arrays. A view's arrays are
        sliced from its base's when first read (`__getattr__`): the draws of an opaque batch are
        joined again (`concatenate`) without their own arrays ever being read."""
        out = ScreenTris.__new__(ScreenTris)
        out.count = b - a
        out.base, out.start = (self, a) if self.base is None else (self.base, self.start + a)
        return out

    def __getattr__(self, name):
        # Called only for a slot not set yet: a view's array, sliced from the base on first use.
        if name in ScreenTris.FIELDS:
            start = self.start
            array = getattr(self.base, name)[start:start + self.count]
            setattr(self, name, array)
            return array
        raise AttributeError(name)

    @staticmethod
    def concatenate(parts: list["ScreenTris"]) -> "ScreenTris":
        """The triangles of every part, in order: a view when the parts are consecutive views of
        one batch, else a copy. (A source index stays the part's own.)"""
        first = parts[0]
        base, end = first.base, first.start
        if base is not None:
            for p in parts:
                if p.base is not base or p.start != end:
                    base = None
                    break
                end += p.count
        if base is not None:
            return base.view(first.start, end)
        out = ScreenTris.__new__(ScreenTris)
        out.count = sum(p.count for p in parts)
        out.base, out.start = None, 0
        for name in ScreenTris.FIELDS:
            setattr(out, name, np.concatenate([getattr(p, name) for p in parts]))
        return out


@inlined
def _plane_distance(p, x, y, z, w, gx, gy):
    if p == 0:
        return z + w          # near
    if p == 1:
        return w - z          # far
    if p == 2:
        return x + gx * w     # guard band left
    if p == 3:
        return gx * w - x     # guard band right
    if p == 4:
        return y + gy * w     # guard band bottom
    if p == 5:
        return gy * w - y     # guard band top
    return w - W_EPSILON      # in front of the eye


@inlined
def _outcode(x, y, z, w, gx, gy):
    """The bit p set for each plane p whose `_plane_distance` is negative; CODE_INVALID if a
    coordinate is NaN or Inf. Without a branch (it runs once a vertex)."""
    finite = (x - x == 0.0) & (y - y == 0.0) & (z - z == 0.0) & (w - w == 0.0)   # (NaN and Inf fail)
    code = np.int32(0)
    for p in range(N_PLANES):
        code |= np.int32(_plane_distance(p, x, y, z, w, gx, gy) < 0.0) << p
    return code if finite else np.int32(CODE_INVALID)


@inlined
def _to_band(c):
    """A window coordinate kept within +-GUARD_BAND_PIXELS (NaN -> -GUARD_BAND_PIXELS)."""
    if not c >= -GUARD_BAND_PIXELS:
        return -GUARD_BAND_PIXELS
    if c > GUARD_BAND_PIXELS:
        return GUARD_BAND_PIXELS
    return c


@inlined
def _project(v, width, height):
    """Window position of a clip-space vertex: snapped x, y (1/256 pixel), z in [0, 1], and 1/w.

    Total, whatever the vertex: w is taken as at least W_EPSILON, x and y are kept in the guard
    band and a NaN depth counts as 0. Vertices inside every clip plane are not changed by this
    (the planes already guarantee it); only a vertex made by clipping can need it, when rounding
    leaves its w at or below 0 (a near-plane intersection from a w = 1e30 vertex toward a w = 0.36
    one computes 1e30 + (0.36 - 1e30) = 0), so that the fixed-point snapping always gets a finite
    number in its range."""
    w = v[3] if v[3] > W_EPSILON else W_EPSILON
    iw = 1.0 / w
    xw = _to_band((v[0] * iw * 0.5 + 0.5) * width)
    yw = _to_band((v[1] * iw * 0.5 + 0.5) * height)
    zw = v[2] * iw * 0.5 + 0.5
    if zw != zw:
        zw = 0.0
    return (np.int64(np.floor(xw * SUBPIXEL + 0.5)), np.int64(np.floor(yw * SUBPIXEL + 0.5)),
            min(max(zw, 0.0), 1.0), iw)


@refcount_free
def _emit_one(pa, pb, pc, wa, wb, wc, width, height, cull, src, emit, o,
              tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront):
    """Project, snap, cull and (if `emit`) store one triangle at index `o`.

    pa, pb, pc are clip-space 4-tuples, wa, wb, wc their weights over the source triangle.
    Returns 1 if the triangle is kept, -1 if culled by facing, 0 if it has no area or no pixel.
    """
    return _emit_projected(_project(pa, width, height), _project(pb, width, height), _project(pc, width, height),
                           wa, wb, wc, width, height, cull, src, emit, o,
                           tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront)


@inlined
def _store3(field, row, a, b, c):
    """field[row] = (a, b, c): one value per vertex of a stored triangle."""
    field[row, 0] = a
    field[row, 1] = b
    field[row, 2] = c


@inlined
def _edge_bias(dx, dy):
    """The fill rule's bias of an edge running (dx, dy): 0 for a top or left edge, else -1."""
    return 0 if (dy < 0 or (dy == 0 and dx < 0)) else -1


@inlined
def _emit_projected(a, b, c, wa, wb, wc, width, height, cull, src, emit, o,
                    tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront):
    """`_emit_one` for vertices already projected and snapped (`_project`'s tuples)."""
    area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
    if area == 0:
        return 0
    front = area > 0
    if (cull == CULL_BACK and not front) or (cull == CULL_FRONT and front):
        return -1
    if not front:  # make every stored triangle counter-clockwise: swap its last two vertices
        b, c = c, b
        wb, wc = wc, wb
        area = -area
    minx = min(a[0], min(b[0], c[0]))
    maxx = max(a[0], max(b[0], c[0]))
    miny = min(a[1], min(b[1], c[1]))
    maxy = max(a[1], max(b[1], c[1]))
    # Pixels whose centre (i + 0.5) lies within the snapped bounds, clamped to the viewport.
    bx0 = max(-((HALF_PIXEL - minx) // SUBPIXEL), 0)
    bx1 = min((maxx - HALF_PIXEL) // SUBPIXEL + 1, width)
    by0 = max(-((HALF_PIXEL - miny) // SUBPIXEL), 0)
    by1 = min((maxy - HALF_PIXEL) // SUBPIXEL + 1, height)
    if bx0 >= bx1 or by0 >= by1:
        return 0
    if emit:
        uo = np.uint64(o)   # (unsigned, as in _batch_triangle)
        _store3(tx, uo, a[0], b[0], c[0])
        _store3(ty, uo, a[1], b[1], c[1])
        _store3(tz, uo, a[2], b[2], c[2])
        _store3(tiw, uo, a[3], b[3], c[3])
        for m in range(3):
            twt[uo, 0, m] = wa[m]
            twt[uo, 1, m] = wb[m]
            twt[uo, 2, m] = wc[m]
        # Edge k runs from vertex k+1 to vertex k+2 with the interior on its left (window y up):
        # it is a left edge if it runs downward, a top edge if it is horizontal and runs leftward.
        tbias[uo, 0] = _edge_bias(c[0] - b[0], c[1] - b[1])
        tbias[uo, 1] = _edge_bias(a[0] - c[0], a[1] - c[1])
        tbias[uo, 2] = _edge_bias(b[0] - a[0], b[1] - a[1])
        tarea[uo] = area
        tsrc[uo] = src
        tbox[uo, 0] = bx0
        tbox[uo, 1] = by0
        tbox[uo, 2] = bx1
        tbox[uo, 3] = by1
        tfront[uo] = front
    return 1


@allocating
def _assemble(ia, ib, ic, src, clip, vcode, vxy, vzw, width, height, gx, gy, cull, emit, o,
              tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront):
    """Assemble the triangle of vertices ia, ib, ic (its draw's triangle `src`); returns (number of
    screen triangles, status). vcode, vxy, vzw: the per-vertex outcodes and projections of
    `_vertex_one`."""
    oa = vcode[ia]
    ob = vcode[ib]
    oc = vcode[ic]
    if ((oa | ob | oc) & CODE_INVALID) != 0:
        return 0, ST_INVALID
    if (oa & ob & oc) != 0:
        return 0, ST_OUTSIDE
    wa = (1.0, 0.0, 0.0)
    wb = (0.0, 1.0, 0.0)
    wc = (0.0, 0.0, 1.0)
    if (oa | ob | oc) == 0:
        # Inside every plane: the vertices' projections are shared with the neighbouring triangles.
        r = _emit_projected((vxy[ia, 0], vxy[ia, 1], vzw[ia, 0], vzw[ia, 1]),
                            (vxy[ib, 0], vxy[ib, 1], vzw[ib, 0], vzw[ib, 1]),
                            (vxy[ic, 0], vxy[ic, 1], vzw[ic, 0], vzw[ic, 1]),
                            wa, wb, wc, width, height, cull, src, emit, o,
                            tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront)
        if r == 1:
            return 1, ST_DRAWN
        return 0, (ST_CULLED if r < 0 else ST_EMPTY)

    # Sutherland-Hodgman against every plane some vertex violates, ping-ponging two buffers.
    pa = (np.float64(clip[ia, 0]), np.float64(clip[ia, 1]), np.float64(clip[ia, 2]), np.float64(clip[ia, 3]))
    pb = (np.float64(clip[ib, 0]), np.float64(clip[ib, 1]), np.float64(clip[ib, 2]), np.float64(clip[ib, 3]))
    pc = (np.float64(clip[ic, 0]), np.float64(clip[ic, 1]), np.float64(clip[ic, 2]), np.float64(clip[ic, 3]))
    poly = np.empty((2, MAX_POLY, 4), np.float64)
    pw = np.empty((2, MAX_POLY, 3), np.float64)
    for c in range(4):
        poly[0, 0, c] = pa[c]
        poly[0, 1, c] = pb[c]
        poly[0, 2, c] = pc[c]
    for c in range(3):
        pw[0, 0, c] = wa[c]
        pw[0, 1, c] = wb[c]
        pw[0, 2, c] = wc[c]
    n = 3
    cur = 0
    planes = oa | ob | oc
    for p in range(N_PLANES):
        if (planes >> p) & 1 == 0:
            continue
        nxt = 1 - cur
        m = 0
        for e in range(n):
            f = (e + 1) % n
            da = _plane_distance(p, poly[cur, e, 0], poly[cur, e, 1], poly[cur, e, 2], poly[cur, e, 3], gx, gy)
            db = _plane_distance(p, poly[cur, f, 0], poly[cur, f, 1], poly[cur, f, 2], poly[cur, f, 3], gx, gy)
            if da >= 0.0:
                for c in range(4):
                    poly[nxt, m, c] = poly[cur, e, c]
                for c in range(3):
                    pw[nxt, m, c] = pw[cur, e, c]
                m += 1
            if (da >= 0.0) != (db >= 0.0):
                # From the inside vertex toward the outside one: identical for both triangles of an edge.
                if da >= 0.0:
                    s, t, d_in, d_out = e, f, da, db
                else:
                    s, t, d_in, d_out = f, e, db, da
                k = d_in / (d_in - d_out)
                for c in range(4):
                    poly[nxt, m, c] = poly[cur, s, c] + k * (poly[cur, t, c] - poly[cur, s, c])
                for c in range(3):
                    pw[nxt, m, c] = pw[cur, s, c] + k * (pw[cur, t, c] - pw[cur, s, c])
                m += 1
        n = m
        cur = nxt
        if n < 3:
            return 0, ST_OUTSIDE
    produced = 0
    any_culled = False
    q0 = (poly[cur, 0, 0], poly[cur, 0, 1], poly[cur, 0, 2], poly[cur, 0, 3])
    w0 = (pw[cur, 0, 0], pw[cur, 0, 1], pw[cur, 0, 2])
    for k in range(1, n - 1):
        q1 = (poly[cur, k, 0], poly[cur, k, 1], poly[cur, k, 2], poly[cur, k, 3])
        q2 = (poly[cur, k + 1, 0], poly[cur, k + 1, 1], poly[cur, k + 1, 2], poly[cur, k + 1, 3])
        w1 = (pw[cur, k, 0], pw[cur, k, 1], pw[cur, k, 2])
        w2 = (pw[cur, k + 1, 0], pw[cur, k + 1, 1], pw[cur, k + 1, 2])
        r = _emit_one(q0, q1, q2, w0, w1, w2,
                      width, height, cull, src, emit, o + produced,
                      tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront)
        if r == 1:
            produced += 1
        elif r < 0:
            any_culled = True
    if produced > 0:
        return produced, ST_CLIPPED
    return 0, (ST_CULLED if any_culled else ST_EMPTY)


@inlined
def _vertex_one(i, clip, width, height, gx, gy, vcode, vxy, vzw):
    """Vertex i: its outcode (CODE_INVALID if a coordinate is NaN or Inf) and its projection
    (snapped x, y; z, 1/w), computed once for all the triangles that share it. The projection is
    read only for a vertex inside every plane (outcode 0); it is stored for every vertex, since
    `_project` is total, so that the loop has no branch."""
    x = np.float64(clip[i, 0])
    y = np.float64(clip[i, 1])
    z = np.float64(clip[i, 2])
    w = np.float64(clip[i, 3])
    vcode[i] = _outcode(x, y, z, w, gx, gy)
    q = _project((x, y, z, w), width, height)
    vxy[i, 0] = q[0]
    vxy[i, 1] = q[1]
    vzw[i, 0] = q[2]
    vzw[i, 1] = q[3]


@inlined
def _triangle(ia, ib, ic, src, clip, vcode, vxy, vzw, width, height, gx, gy, cull, emit, o,
              tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront):
    """A triangle (counted, or stored at o): an inlined path when no plane clips it, else _assemble."""
    if (vcode[ia] | vcode[ib] | vcode[ic]) == 0:
        r = _emit_projected((vxy[ia, 0], vxy[ia, 1], vzw[ia, 0], vzw[ia, 1]),
                            (vxy[ib, 0], vxy[ib, 1], vzw[ib, 0], vzw[ib, 1]),
                            (vxy[ic, 0], vxy[ic, 1], vzw[ic, 0], vzw[ic, 1]),
                            (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), width, height, cull, src, emit, o,
                            tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront)
        return (1 if r == 1 else 0), (ST_DRAWN if r == 1 else (ST_CULLED if r < 0 else ST_EMPTY))
    # (emit and o as plain bool and int64: passed as the count pass's constants, they would make
    # numba compile _assemble, four seconds, once more for them)
    return _assemble(ia, ib, ic, src, clip, vcode, vxy, vzw, width, height, gx, gy, cull, np.bool_(emit),
                     np.int64(o), tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront)


@inlined
def _draw_of(i, first):
    """The draw whose triangles first[d] .. first[d + 1] hold triangle i (first ascending, first[0] = 0)."""
    lo = 0
    hi = first.shape[0] - 2
    while lo < hi:
        mid = (lo + hi + 1) >> 1
        if first[mid] <= i:
            lo = mid
        else:
            hi = mid - 1
    return lo


@inlined
def _batch_triangle(i, d, first, vfirst, culls, clip, indices, vcode, vxy, vzw, width, height, gx, gy, emit, o,
                    tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront):
    """Triangle i of the batch, of draw d: its draw's vertex indices moved to the batch's vertices."""
    v0 = vfirst[d]
    # Vertex and triangle indices are never negative: unsigned ones spare numba's wraparound test
    # on every access.
    t = np.uint64(i)
    return _triangle(np.uint64(indices[t, 0] + v0), np.uint64(indices[t, 1] + v0), np.uint64(indices[t, 2] + v0),
                     i - first[d], clip,
                     vcode, vxy, vzw, width, height, gx, gy, culls[d], emit, o,
                     tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront)


@inlined
def _count_chunk(c, first, vfirst, culls, clip, indices, vcode, vxy, vzw, width, height, gx, gy,
                 counts, status, chunk_total, chunk_hist, dx, dz, darea, dwt, dsrc, dbox, dfront):
    """The count pass over chunk c of the triangles: how many screen triangles each makes, its
    status, and the chunk's totals. (dx .. dfront: stand-ins for the outputs, never written.)"""
    n = indices.shape[0]
    total = 0
    h_drawn = h_clipped = h_invalid = h_outside = h_culled = h_empty = 0
    d = _draw_of(c * CHUNK, first)
    for i in range(c * CHUNK, min(c * CHUNK + CHUNK, n)):
        while i >= first[d + 1]:   # (the chunk's triangles are consecutive: their draws go up)
            d += 1
        k, st = _batch_triangle(i, d, first, vfirst, culls, clip, indices, vcode, vxy, vzw, width, height, gx, gy,
                                False, 0, dx, dx, dz, dz, darea, dx, dwt, dsrc, dbox, dfront)
        counts[i] = k
        status[i] = st
        total += k
        # (counted in registers: an increment of chunk_hist[c, st] waited for the one before)
        h_drawn += st == ST_DRAWN
        h_clipped += st == ST_CLIPPED
        h_invalid += st == ST_INVALID
        h_outside += st == ST_OUTSIDE
        h_culled += st == ST_CULLED
        h_empty += st == ST_EMPTY
    chunk_hist[c, ST_DRAWN] = h_drawn
    chunk_hist[c, ST_CLIPPED] = h_clipped
    chunk_hist[c, ST_INVALID] = h_invalid
    chunk_hist[c, ST_OUTSIDE] = h_outside
    chunk_hist[c, ST_CULLED] = h_culled
    chunk_hist[c, ST_EMPTY] = h_empty
    chunk_total[c] = total


@inlined
def _emit_chunk(c, first, vfirst, culls, clip, indices, vcode, vxy, vzw, width, height, gx, gy,
                counts, chunk_start, tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront):
    """The emit pass over chunk c: its screen triangles stored from the chunk's offset on."""
    o = chunk_start[c]
    d = _draw_of(c * CHUNK, first)
    for i in range(c * CHUNK, min(c * CHUNK + CHUNK, indices.shape[0])):
        while i >= first[d + 1]:
            d += 1
        if counts[i] > 0:  # culled, empty, outside and invalid triangles store nothing
            _batch_triangle(i, d, first, vfirst, culls, clip, indices, vcode, vxy, vzw, width, height, gx, gy,
                            True, o, tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront)
            o += counts[i]


@inlined
def _draw_box(d, out_first, tbox, boxes):
    """boxes[d] = the box of draw d's screen triangles (left 0 when it has none)."""
    a = out_first[d]
    b = out_first[d + 1]
    if b > a:
        x0, y0, x1, y1 = tbox[a, 0], tbox[a, 1], tbox[a, 2], tbox[a, 3]
        for t in range(a + 1, b):
            x0 = min(x0, tbox[t, 0])
            y0 = min(y0, tbox[t, 1])
            x1 = max(x1, tbox[t, 2])
            y1 = max(y1, tbox[t, 3])
        boxes[d, 0] = x0
        boxes[d, 1] = y0
        boxes[d, 2] = x1
        boxes[d, 3] = y1


@kernel(parallel=True)
def _setup(clip, indices, first, vfirst, culls, width, height, gx, gy, stride):
    """The whole setup of a batch of draws in one call: vertices, then a count pass and an emit
    pass over the triangles, CHUNK at a time, each chunk storing from the prefix sum of the
    chunks before it (so the output order is the submission order at any thread count).

    The batch's vertices are `clip`, draw d's are rows vfirst[d] .. vfirst[d + 1]; its triangles
    are rows first[d] .. first[d + 1] of `indices`, which index its own vertices, and it culls by
    culls[d]. Every triangle is set up as if its draw were alone (a screen triangle's `source` is
    its draw's triangle index). The parallel passes visit the chunks in `stride` order
    (softgfx.work_order). Returns the ScreenTris fields, the per-triangle status, the status
    histogram and, per draw, where its screen triangles start (d + 1 offsets) and the box of its
    pixels (x0, y0, x1, y1; all 0 when it has none)."""
    nv = clip.shape[0]
    n = indices.shape[0]
    nd = culls.shape[0]
    chunks = (n + CHUNK - 1) // CHUNK
    vcode = np.empty(nv, np.int32)
    vxy = np.empty((nv, 2), np.int64)
    vzw = np.empty((nv, 2), np.float64)
    for i in prange(nv):
        _vertex_one(i, clip, width, height, gx, gy, vcode, vxy, vzw)
    counts = np.empty(n, np.int64)
    status = np.empty(n, np.int8)
    chunk_total = np.empty(chunks, np.int64)
    chunk_hist = np.empty((chunks, len(STATUS_NAMES)), np.int64)
    dx = np.empty((1, 3), np.int64)
    dz = np.empty((1, 3), np.float64)
    darea = np.empty(1, np.int64)
    dwt = np.empty((1, 3, 3), np.float64)
    dsrc = np.empty(1, np.int32)
    dbox = np.empty((1, 4), np.int32)
    dfront = np.empty(1, np.bool_)
    for step in prange(chunks):
        _count_chunk((np.int64(step) * stride) % chunks, first, vfirst, culls, clip, indices, vcode, vxy, vzw,
                     width, height, gx, gy, counts, status, chunk_total, chunk_hist,
                     dx, dz, darea, dwt, dsrc, dbox, dfront)
    chunk_start = np.empty(chunks + 1, np.int64)
    chunk_start[0] = 0
    hist = np.empty(len(STATUS_NAMES), np.int64)
    zero_fill(hist)
    for c in range(chunks):
        chunk_start[c + 1] = chunk_start[c] + chunk_total[c]
        for k in range(len(STATUS_NAMES)):
            hist[k] += chunk_hist[c, k]
    m = chunk_start[chunks]
    tx = np.empty((m, 3), np.int64)
    ty = np.empty((m, 3), np.int64)
    tz = np.empty((m, 3), np.float64)
    tiw = np.empty((m, 3), np.float64)
    tarea = np.empty(m, np.int64)
    tbias = np.empty((m, 3), np.int64)
    twt = np.empty((m, 3, 3), np.float64)
    tsrc = np.empty(m, np.int32)
    tbox = np.empty((m, 4), np.int32)
    tfront = np.empty(m, np.bool_)
    for step in prange(chunks):
        _emit_chunk((np.int64(step) * stride) % chunks, first, vfirst, culls, clip, indices, vcode, vxy, vzw,
                    width, height, gx, gy, counts, chunk_start, tx, ty, tz, tiw, tarea, tbias, twt, tsrc,
                    tbox, tfront)
    # Where each draw's screen triangles start: its first triangle's chunk offset plus the counts
    # before it in that chunk.
    out_first = np.empty(nd + 1, np.int64)
    for d in range(nd + 1):
        i = first[d]
        c = i // CHUNK
        o = chunk_start[min(c, chunks)]
        for j in range(c * CHUNK, i):
            o += counts[j]
        out_first[d] = o
    boxes = np.empty((nd, 4), np.int32)
    zero_fill(boxes.reshape(-1))
    for d in range(nd):   # (a few draws: waking the threads would cost more than this)
        _draw_box(d, out_first, tbox, boxes)
    return tx, ty, tz, tiw, tarea, tbias, twt, tsrc, tbox, tfront, status, out_first, hist, boxes


def guard_band(width: int, height: int) -> tuple[float, float]:
    """Clip-space guard-band factors: |x| <= gx * w keeps window x within +-GUARD_BAND_PIXELS."""
    return 2.0 * GUARD_BAND_PIXELS / width - 1.0, 2.0 * GUARD_BAND_PIXELS / height - 1.0


def setup_batch(clip: np.ndarray, indices: np.ndarray, first: np.ndarray, vfirst: np.ndarray,
                culls: np.ndarray, width: int, height: int):
    """Set up a batch of draws together (see `_setup`); the same triangles, bit for bit, as
    setting up each draw alone. Returns (ScreenTris of the batch, status per triangle, per-draw
    start of its screen triangles (d + 1), the status histogram (6,), per-draw box (d, 4)).

    Each draw's indices must lie in its own vertices (pipeline.Mesh checks them); the layout
    arrays are checked here, since the kernel reads by them without bounds checks."""
    nd = culls.shape[0]
    for name, starts, total in (("first", first, indices.shape[0]), ("vfirst", vfirst, clip.shape[0])):
        if (nd < 1 or starts.shape != (nd + 1,) or starts[0] != 0 or starts[-1] != total
                or (nd > 1 and bool((starts[1:] < starts[:-1]).any()))):
            raise ValueError(f"setup_batch: {name} must rise from 0 to {total} in {nd + 1} steps, got {starts}")
    if indices.flags.writeable:
        # A read-only view: meshes' indices are read-only, joined ones are not, and numba compiles a
        # kernel once per flavour (this one takes half a minute).
        indices = indices.view()
        indices.flags.writeable = False
    gx, gy = guard_band(width, height)
    chunks = max(1, -(-indices.shape[0] // CHUNK))
    out = _setup(clip, indices, first, vfirst, culls, width, height, gx, gy, spread_stride(chunks))
    return ScreenTris.from_arrays(*out[:10]), out[10], out[11], out[12], out[13]


def setup_triangles(clip: np.ndarray, indices: np.ndarray, width: int, height: int, cull: int):
    """Screen triangles of one draw, the per-input-triangle status (ST_* codes) and how many
    triangles have each status."""
    tris, status, _, hist, _ = setup_batch(clip, indices, np.array([0, indices.shape[0]], np.int64),
                                           np.array([0, clip.shape[0]], np.int64), np.array([cull], np.int64),
                                           width, height)
    return tris, status, hist
