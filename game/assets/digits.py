"""3D score digits: extruded seven-segment glyphs, one closed mesh per digit 0-9.

Each lit segment is a hexagonal bar (pointed ends, a small gap to its neighbours) extruded through
the glyph's depth: a front face (+Z), a back face and six side quads, all with flat normals,
20 triangles per segment (a "1" has 40, an "8" 140). Every segment is a closed prism on its own, so
each digit is watertight. The glyph cell is 0.3 wide, 0.5 tall and 0.075 deep (the game
draws it at scale 1.5: the original's digits stood about 0.75 units tall), centred at the origin
and facing +Z; as on a seven-segment display, digits keep their place in the cell (the "1" sits on
the right). UVs: the front and back map the cell's x, y to [0, 1]; the sides run around the
outline (u) and through the depth (v).
"""
from __future__ import annotations

import numpy as np

from softgfx.mesh import MeshData, compute_tangents
from softgfx.transform import length

__all__ = ["WIDTH", "HEIGHT", "DEPTH", "SEGMENTS", "make_digit", "make_digits"]

WIDTH, HEIGHT, DEPTH = 0.3, 0.5, 0.075   # the original's digits are about this tall
BAR = 0.06            # segment thickness
GAP = 0.009           # clearance between neighbouring segments' tips

# Segment name -> (start, end) of its centre line in the cell.
_X = WIDTH / 2 - BAR / 2
_Y = HEIGHT / 2 - BAR / 2
_CENTRE_LINES = {
    "a": ((-_X, _Y), (_X, _Y)), "b": ((_X, _Y), (_X, 0.0)), "c": ((_X, 0.0), (_X, -_Y)),
    "d": ((-_X, -_Y), (_X, -_Y)), "e": ((-_X, -_Y), (-_X, 0.0)), "f": ((-_X, 0.0), (-_X, _Y)),
    "g": ((-_X, 0.0), (_X, 0.0)),
}
# The lit segments of each digit (a top, b top right, c bottom right, d bottom, e bottom left,
# f top left, g middle).
SEGMENTS = ("abcdef", "bc", "abdeg", "abcdg", "bcfg", "acdfg", "acdefg", "abc", "abcdefg", "abcdfg")


def _hexagon(start, end) -> np.ndarray:
    """The (6, 2) outline of a segment, counter-clockwise seen from +Z."""
    a, b = np.asarray(start, np.float64), np.asarray(end, np.float64)
    axis = (b - a) / length(b - a)
    side = np.array([-axis[1], axis[0]])          # axis rotated +90 degrees
    h = BAR / 2
    a, b = a + GAP * axis, b - GAP * axis
    pts = [a, a + h * axis - h * side, b - h * axis - h * side, b, b - h * axis + h * side,
           a + h * axis + h * side]
    return np.array(pts)


def _prism(outline: np.ndarray):
    """Positions, normals, UVs and triangles of a convex outline extruded through DEPTH."""
    n = len(outline)
    zf, zb = DEPTH / 2, -DEPTH / 2
    pos, nor, uv, tri = [], [], [], []

    def cell_uv(p):
        return np.stack([p[:, 0] / WIDTH + 0.5, p[:, 1] / HEIGHT + 0.5], 1)

    # Front (+Z, CCW as given) and back (-Z, reversed), fans over the convex outline.
    fan = np.array([[0, i, i + 1] for i in range(1, n - 1)])
    pos.append(np.column_stack([outline, np.full(n, zf)]))
    nor.append(np.tile([0.0, 0.0, 1.0], (n, 1)))
    uv.append(cell_uv(outline))
    tri.append(fan)
    pos.append(np.column_stack([outline, np.full(n, zb)]))
    nor.append(np.tile([0.0, 0.0, -1.0], (n, 1)))
    uv.append(cell_uv(outline) * [-1.0, 1.0] + [1.0, 0.0])   # mirrored: reads right from behind
    tri.append(fan[:, [0, 2, 1]] + n)

    # Sides: one quad per outline edge, facing outward.
    perimeter = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.roll(outline, -1, 0) - outline, axis=1))])
    base = 2 * n
    for i in range(n):
        p0, p1 = outline[i], outline[(i + 1) % n]
        e = p1 - p0
        out = np.array([e[1], -e[0], 0.0]) / length(e)
        pos.append(np.array([[*p0, zb], [*p1, zb], [*p1, zf], [*p0, zf]]))
        nor.append(np.tile(out, (4, 1)))
        u0, u1 = perimeter[i] / perimeter[-1], perimeter[i + 1] / perimeter[-1]
        uv.append(np.array([[u0, 0.0], [u1, 0.0], [u1, 1.0], [u0, 1.0]]))
        tri.append(np.array([[0, 1, 2], [0, 2, 3]]) + base)
        base += 4
    return np.concatenate(pos), np.concatenate(nor), np.concatenate(uv), np.concatenate(tri)


def make_digit(d: int) -> MeshData:
    """The glyph of digit d (0-9) as a closed mesh (see the module docstring)."""
    if not isinstance(d, (int, np.integer)) or isinstance(d, bool):
        raise TypeError(f"make_digit: d must be an int, got {type(d).__name__}")
    if not 0 <= d <= 9:
        raise ValueError(f"make_digit: d must be in 0..9, got {d}")
    pos, nor, uv, tri = [], [], [], []
    offset = 0
    for name in SEGMENTS[d]:
        p, n, t, i = _prism(_hexagon(*_CENTRE_LINES[name]))
        pos.append(p), nor.append(n), uv.append(t), tri.append(i + offset)
        offset += len(p)
    p, n, t, i = (np.concatenate(a) for a in (pos, nor, uv, tri))
    return MeshData(p, n, t, compute_tangents(p, n, t, i), i.astype(np.int32))


def make_digits() -> list[MeshData]:
    """The ten glyphs, index = digit."""
    return [make_digit(d) for d in range(10)]
