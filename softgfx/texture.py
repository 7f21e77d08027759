"""2D textures: storage with a mip chain, and the samplers fragment programs call from numba.

A texture reaches a numba kernel as two arrays (so that kernels taking textures stay cacheable):
- `texels`: float32, 1-D, every mip level one after the other, each level row-major (h, w, channels),
  row 0 = t = 0 (the first row GL uploads);
- `info`: float64, 1-D: a header (`INFO_*` indices), then (w, h, offset) per level, then per level
  the integers the sampler's common case reads (`LEVEL_TABLE`: w, h, offset and the two wrap
  masks), stored as int64 bits and read through `info.view(np.int64)`.
Sampling follows the GL rules: texel centres at half-integers, `floor(u * w - 0.5)` for bilinear, wrap
per axis, lambda = log2 of the larger screen-space footprint for mip selection, and missing channels
read as (r, 0, 0, 1).
"""
from __future__ import annotations

import itertools

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from .jit import allocating, inlined, refcount_free
from .shading import log2_of_parts

WRAP_MODES = {"repeat": 0, "clamp_to_edge": 1, "clamp_to_border": 2}
FILTERS = {"nearest": 0, "bilinear": 1, "trilinear": 2}

INFO_LEVELS, INFO_WRAP_S, INFO_WRAP_T, INFO_FILTER, INFO_CHANNELS = 0, 1, 2, 3, 4
INFO_BORDER = 5  # 4 floats
INFO_SCALE = 9   # texel value = stored value * scale: 1 for float32 storage, 1/255 for uint8
# Depth-target views only (see DepthTarget): which blocks of 2^s x 2^s texels still hold the clear
# value, s = info[INFO_CLEAN_SHIFT] (0 for other textures: no blocks); the mask (1.0 = drawn since
# the clear, or unknown) is CLEAN_COLS wide and starts at info[INFO_CLEAN_MASK].
INFO_CLEAN_SHIFT, INFO_CLEAN_VALUE, INFO_CLEAN_MASK, INFO_CLEAN_COLS = 10, 11, 12, 13
INFO_HEADER = 16
STORAGES = ("float32", "uint8")
INFO_LEVEL_STRIDE = 3
# Per level, after the (w, h, offset) floats: w, h, offset, and the masks that wrap a texel index
# (w - 1 for a power-of-two size that repeats, else -1: no change), as int64.
LEVEL_TABLE = 5
_SERIALS = itertools.count(1)


def _mip_chain(level0: np.ndarray) -> list[np.ndarray]:
    """Successive 2x2 box-filtered levels down to 1x1 (odd sizes drop their last row/column's pair)."""
    levels = [level0]
    cur = level0.astype(np.float64)
    while cur.shape[0] > 1 or cur.shape[1] > 1:
        h, w = cur.shape[:2]
        nh, nw = max(1, h // 2), max(1, w // 2)
        ys = np.minimum(np.arange(nh) * 2, h - 1)
        xs = np.minimum(np.arange(nw) * 2, w - 1)
        ys1 = np.minimum(ys + 1, h - 1)
        xs1 = np.minimum(xs + 1, w - 1)
        cur = 0.25 * (cur[ys][:, xs] + cur[ys][:, xs1] + cur[ys1][:, xs] + cur[ys1][:, xs1])
        levels.append(cur.astype(np.float32))
    return levels


class Texture:
    """An immutable 2D texture (its `serial` names its contents for the shade cache).

    `data` is (h, w) or (h, w, c) with c in 1..4; uint8 data is scaled to [0, 1]. Row 0 is t = 0.
    `filter`: 'nearest', 'bilinear' or 'trilinear' (GL's LINEAR_MIPMAP_LINEAR; builds mipmaps).
    `wrap` (or `wrap_s`/`wrap_t`): 'repeat', 'clamp_to_edge' or 'clamp_to_border' (with `border`).
    `storage`: 'float32', or 'uint8' (RGBA8-like: values rounded to 1/255, a quarter of the memory,
    as the PNG textures of the original sat on its GPU); mip levels are filtered before rounding.
    """

    def __init__(self, data, *, filter: str = "bilinear", wrap: str = "repeat",
                 wrap_s: str | None = None, wrap_t: str | None = None,
                 border=(0.0, 0.0, 0.0, 0.0), name: str = "texture", storage: str = "float32"):
        if storage not in STORAGES:
            raise ValueError(f"Texture '{name}': storage must be one of {STORAGES}, got {storage!r}")
        arr = np.asarray(data)
        if arr.dtype == np.uint8:
            arr = arr.astype(np.float32) / np.float32(255.0)
        elif arr.dtype.kind != "f":
            raise TypeError(f"Texture '{name}': data must be uint8 or floating point, got {arr.dtype}")
        if arr.ndim == 2:
            arr = arr[:, :, None]
        if arr.ndim != 3 or not (1 <= arr.shape[2] <= 4) or arr.shape[0] < 1 or arr.shape[1] < 1:
            raise ValueError(f"Texture '{name}': data must have shape (h, w) or (h, w, 1..4), got {np.shape(data)}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"Texture '{name}': data contains NaN or Inf")
        for label, mode in (("filter", filter),):
            if mode not in FILTERS:
                raise ValueError(f"Texture '{name}': unknown {label} {mode!r}; use one of {sorted(FILTERS)}")
        ws, wt = wrap_s or wrap, wrap_t or wrap
        for mode in (ws, wt):
            if mode not in WRAP_MODES:
                raise ValueError(f"Texture '{name}': unknown wrap mode {mode!r}; use one of {sorted(WRAP_MODES)}")
        self.name = name
        self.serial = next(_SERIALS)
        self.dynamic = False
        self.source = None   # the depth target a dynamic texture views (from_depth)
        self.height, self.width, self.channels = arr.shape
        level0 = np.ascontiguousarray(arr, dtype=np.float32)
        levels = _mip_chain(level0) if filter == "trilinear" else [level0]
        flat = np.concatenate([lv.reshape(-1) for lv in levels])
        if storage == "uint8":
            self.texels = np.floor(np.clip(flat, 0.0, 1.0) * np.float32(255.0) + np.float32(0.5)).astype(np.uint8)
        else:
            self.texels = flat.astype(np.float32)
        self.info = _make_info(levels, self.channels, WRAP_MODES[ws], WRAP_MODES[wt], FILTERS[filter], border)
        self.info[INFO_SCALE] = np.float32(1.0 / 255.0) if storage == "uint8" else 1.0

    @classmethod
    def from_depth(cls, depth_target, border_depth: float = 1.0, name: str = "depth map") -> "Texture":
        """A nearest-filtered, clamp-to-border view of a depth target (no copy: it sees later renders,
        so it is `dynamic`: draws whose cached part would read it are not cached)."""
        tex = cls.__new__(cls)
        tex.serial = next(_SERIALS)
        tex.dynamic = True
        tex.source = depth_target
        d = depth_target.data
        tex.name, tex.height, tex.width, tex.channels = name, d.shape[0], d.shape[1], 1
        tex.texels = d.reshape(-1)
        info = _make_info([d[:, :, None]], 1, WRAP_MODES["clamp_to_border"], WRAP_MODES["clamp_to_border"],
                          FILTERS["nearest"], (border_depth, 0.0, 0.0, 1.0))
        tex.info = depth_target.attach_view(info)
        return tex

    @property
    def levels(self) -> int:
        return int(self.info[INFO_LEVELS])

    def __repr__(self) -> str:
        return f"Texture({self.name!r}, {self.width}x{self.height}x{self.channels}, levels={self.levels})"


def _make_info(levels, channels, wrap_s, wrap_t, filt, border) -> np.ndarray:
    n = len(levels)
    info = np.zeros(INFO_HEADER + (INFO_LEVEL_STRIDE + LEVEL_TABLE) * n, dtype=np.float64)
    info[INFO_LEVELS], info[INFO_WRAP_S], info[INFO_WRAP_T] = n, wrap_s, wrap_t
    info[INFO_FILTER], info[INFO_CHANNELS] = filt, channels
    info[INFO_BORDER:INFO_BORDER + 4] = np.asarray(border, dtype=np.float32)
    info[INFO_SCALE] = 1.0
    table = info[INFO_HEADER + INFO_LEVEL_STRIDE * n:].view(np.int64)
    offset = 0
    for k, lv in enumerate(levels):
        h, w = lv.shape[0], lv.shape[1]
        base = INFO_HEADER + INFO_LEVEL_STRIDE * k
        info[base], info[base + 1], info[base + 2] = w, h, offset
        table[LEVEL_TABLE * k:LEVEL_TABLE * (k + 1)] = (w, h, offset, _wrap_mask(w, wrap_s), _wrap_mask(h, wrap_t))
        offset += h * w * channels
    return info


def _wrap_mask(n: int, mode: int) -> int:
    """What `_wrap` does to an index of a footprint inside the level, as a mask: n - 1 for a
    power-of-two size that repeats, else all bits (no change)."""
    return n - 1 if mode == WRAP_MODES["repeat"] and n & (n - 1) == 0 else -1


# ----------------------------------------------------------------------------------- numba samplers

@inlined
def _wrap(i, n, mode):
    """Texel index after wrapping; -1 means 'outside: use the border colour'."""
    if mode == 0:
        if n & (n - 1) == 0:
            return i & (n - 1)   # a power-of-two size: the same as the modulo, without a division
        r = i % n
        return r + n if r < 0 else r
    if mode == 1:
        return 0 if i < 0 else (n - 1 if i >= n else i)
    return -1 if (i < 0 or i >= n) else i


@refcount_free
def texel_fetch(texels, info, level, ix, iy):
    """The texel at integer coordinates (ix, iy) of `level`, wrapped; an RGBA float32 tuple."""
    base = INFO_HEADER + INFO_LEVEL_STRIDE * level
    w = np.int64(info[base])
    h = np.int64(info[base + 1])
    x = _wrap(ix, w, np.int64(info[INFO_WRAP_S]))
    y = _wrap(iy, h, np.int64(info[INFO_WRAP_T]))
    if x < 0 or y < 0:
        return (np.float32(info[INFO_BORDER]), np.float32(info[INFO_BORDER + 1]),
                np.float32(info[INFO_BORDER + 2]), np.float32(info[INFO_BORDER + 3]))
    ch = np.int64(info[INFO_CHANNELS])
    p = np.int64(info[base + 2]) + (y * w + x) * ch
    return _texel(texels, 0, p, ch, np.float32(info[INFO_SCALE]))


@inlined
def _texel(texels, base, p, ch, scale):
    """The RGBA of the texel at element offset p (missing channels read as (r, 0, 0, 1))."""
    q = np.uint64(base + p)   # (offsets are never negative: unsigned, numba adds no wraparound)
    r = np.float32(texels[q]) * scale
    g = np.float32(texels[q + np.uint64(1)]) * scale if ch > 1 else np.float32(0.0)
    b = np.float32(texels[q + np.uint64(2)]) * scale if ch > 2 else np.float32(0.0)
    a = np.float32(texels[q + np.uint64(3)]) * scale if ch > 3 else np.float32(1.0)
    return (r, g, b, a)


@inlined
def sampler_params(info):
    """What every sample reads of a texture's header, decoded once for a run of fragments:
    (filter, channels, wrap_s, wrap_t, scale, top level)."""
    return (np.int64(info[INFO_FILTER]), np.int64(info[INFO_CHANNELS]), np.int64(info[INFO_WRAP_S]),
            np.int64(info[INFO_WRAP_T]), np.float32(info[INFO_SCALE]), np.int32(info[INFO_LEVELS] - 1))


@inlined
def _sample_level(texels, info, params, level, u, v, linear):
    _, ch, wrap_s, wrap_t, scale, _ = params
    hdr = INFO_HEADER + INFO_LEVEL_STRIDE * level
    w = np.int64(info[hdr])
    h = np.int64(info[hdr + 1])
    base = np.int64(info[hdr + 2])
    if not linear:
        x = _wrap(np.int64(np.floor(u * np.float32(w))), w, wrap_s)
        y = _wrap(np.int64(np.floor(v * np.float32(h))), h, wrap_t)
        if x < 0 or y < 0:
            return (np.float32(info[INFO_BORDER]), np.float32(info[INFO_BORDER + 1]),
                    np.float32(info[INFO_BORDER + 2]), np.float32(info[INFO_BORDER + 3]))
        return _texel(texels, base, (y * w + x) * ch, ch, scale)
    x = u * np.float32(w) - np.float32(0.5)
    y = v * np.float32(h) - np.float32(0.5)
    fx = np.floor(x)
    fy = np.floor(y)
    ax = x - fx   # (exact, in float32)
    ay = y - fy
    ix = np.int64(fx)
    iy = np.int64(fy)
    if ix >= 0 and iy >= 0 and ix + 1 < w and iy + 1 < h:
        # The whole 2x2 footprint is inside the level: no wrapping to do.
        x0, x1, y0, y1 = ix, ix + 1, iy, iy + 1
    else:
        x0, x1 = _wrap(ix, w, wrap_s), _wrap(ix + 1, w, wrap_s)
        y0, y1 = _wrap(iy, h, wrap_t), _wrap(iy + 1, h, wrap_t)
        if x0 < 0 or x1 < 0 or y0 < 0 or y1 < 0:
            return _bilinear_with_border(texels, info, level, ix, iy, ax, ay)
    return _blend_texels(texels, base + (y0 * w + x0) * ch, base + (y0 * w + x1) * ch,
                         base + (y1 * w + x0) * ch, base + (y1 * w + x1) * ch, ch, ax, ay, scale)


@inlined
def _blend_channel(texels, p00, p10, p01, p11, w00, w10, w01, w11):
    # (unsigned offsets, as in _texel)
    return (w00 * np.float32(texels[np.uint64(p00)]) + w10 * np.float32(texels[np.uint64(p10)])
            + w01 * np.float32(texels[np.uint64(p01)]) + w11 * np.float32(texels[np.uint64(p11)]))


@inlined
def _blend_texels(texels, p00, p10, p01, p11, ch, ax, ay, scale):
    """The bilinear blend of the four texels at element offsets p00 .. p11 with weights from the
    fractions (ax, ay), one channel at a time, times the storage's scale; missing channels read
    as (r, 0, 0, 1)."""
    one = np.float32(1.0)
    w00 = (one - ax) * (one - ay)
    w10 = ax * (one - ay)
    w01 = (one - ax) * ay
    w11 = ax * ay
    r = _blend_channel(texels, p00, p10, p01, p11, w00, w10, w01, w11) * scale
    g = np.float32(0.0)
    b = np.float32(0.0)
    a = one
    if ch > 1:
        g = _blend_channel(texels, p00 + 1, p10 + 1, p01 + 1, p11 + 1, w00, w10, w01, w11) * scale
    if ch > 2:
        b = _blend_channel(texels, p00 + 2, p10 + 2, p01 + 2, p11 + 2, w00, w10, w01, w11) * scale
    if ch > 3:
        a = _blend_channel(texels, p00 + 3, p10 + 3, p01 + 3, p11 + 3, w00, w10, w01, w11) * scale
    return (r, g, b, a)


@inlined
def _blend4(t00, t10, t01, t11, ax, ay):
    one = np.float32(1.0)
    w00 = (one - ax) * (one - ay)
    w10 = ax * (one - ay)
    w01 = (one - ax) * ay
    w11 = ax * ay
    return (w00 * t00[0] + w10 * t10[0] + w01 * t01[0] + w11 * t11[0],
            w00 * t00[1] + w10 * t10[1] + w01 * t01[1] + w11 * t11[1],
            w00 * t00[2] + w10 * t10[2] + w01 * t01[2] + w11 * t11[2],
            w00 * t00[3] + w10 * t10[3] + w01 * t01[3] + w11 * t11[3])


@refcount_free
def _bilinear_with_border(texels, info, level, ix, iy, ax, ay):
    t00 = texel_fetch(texels, info, level, ix, iy)
    t10 = texel_fetch(texels, info, level, ix + 1, iy)
    t01 = texel_fetch(texels, info, level, ix, iy + 1)
    t11 = texel_fetch(texels, info, level, ix + 1, iy + 1)
    return _blend4(t00, t10, t01, t11, ax, ay)


@inlined
def _is_bad(x):
    return not (abs(x) < np.float32(1e30))


@inlined
def mip_level(rho2, top):
    """(level, blend) of trilinear filtering for lambda = log2(rho) = 0.5 log2(rho2), on levels
    0 .. top (int32): level = floor(lambda) and blend = lambda - level; (0, 0) for rho2 <= 1
    (magnification; a NaN footprint too) and (top, 0) at and beyond the last level.

    The level comes exactly from rho2's exponent bits and the blend from softgfx.shading's log2 of
    the rest (the same bits on every machine, and a fraction of a library call's cost). Without a
    branch, so that a loop of them vectorises (`mip_lods`)."""
    minified = rho2 > np.float32(1.0)
    bits = np.float32(rho2 if minified else np.float32(1.0)).view(np.int32)
    e = (bits >> np.int32(23)) - np.int32(127)   # rho2 = m 2^e, m in [1, 2), e >= 0
    level = e >> np.int32(1)
    # lambda - level = 0.5 log2(m 2^(e & 1)) = 0.5 log2(rho2 / 4^level), from [1, 4): exact
    m = np.int32((bits & np.int32(0x7FFFFF)) | np.int32(127 << 23)).view(np.float32)
    blend = np.float32(0.5) * log2_of_parts(e & np.int32(1), m)
    inside = minified and level < top
    return (level if level < top else top), (blend if inside else np.float32(0.0))


@inlined
def footprint2(w0, h0, dudx, dvdx, dudy, dvdy):
    """rho2: the square of the larger of the two footprint lengths of the uv derivatives, in
    level-0 texels of a w0 x h0 texture (float32)."""
    ax = np.float32(dudx) * w0
    ay = np.float32(dvdx) * h0
    bx = np.float32(dudy) * w0
    by = np.float32(dvdy) * h0
    return max(ax * ax + ay * ay, bx * bx + by * by)


@inlined
def mip_lod(w0, h0, top, dudx, dvdx, dudy, dvdy):
    """`mip_level` of the uv derivatives' footprint (`footprint2`)."""
    return mip_level(footprint2(w0, h0, dudx, dvdx, dudy, dvdy), top)


@allocating
def mip_lods(deriv, infos):
    """`mip_lod` of each texture of `infos` (a tuple of info vectors) for each row of a run's uv
    derivatives (F, 4: du/dx, dv/dx, du/dy, dv/dy): (levels (T, F) int32, blends (T, F) float32),
    zeros for a texture without mipmaps. One loop per texture, which vectorises."""
    n = deriv.shape[0]
    levels = np.empty((len(infos), n), np.int32)
    blends = np.empty((len(infos), n), np.float32)
    for k in range(len(infos)):
        info = infos[k]
        lv = levels[k]
        bl = blends[k]
        if np.int64(info[INFO_FILTER]) != 2:
            for i in range(n):
                lv[i] = 0
                bl[i] = np.float32(0.0)
            continue
        w0 = np.float32(info[INFO_HEADER])
        h0 = np.float32(info[INFO_HEADER + 1])
        top = np.int32(info[INFO_LEVELS] - 1)
        # (`mip_lod` in two loops, the footprint first: LLVM vectorises both, but not the two in one)
        for i in range(n):
            bl[i] = footprint2(w0, h0, deriv[i, 0], deriv[i, 1], deriv[i, 2], deriv[i, 3])
        for i in range(n):
            level, blend = mip_level(bl[i], top)
            lv[i] = level
            bl[i] = blend
    return levels, blends


@intrinsic
def _blend_texel_vectors(typingctx, texels, q00, q10, q01, q11, w00, w10, w01, w11, scale):
    """The four elements from each offset q (uint64) of a float32 or uint8 1-D array, as one
    4-float vector per offset, blended: ((w00 t00 + w10 t10) + w01 t01) + w11 t11, times scale.

    One vector operation does the work of four channels, each lane the IEEE float32 arithmetic of
    the channel's scalar expression in the same order (no fast-math flags: nothing fused or
    reordered), so the bits are `_blend_texels`' on every CPU. The caller keeps every q + 3
    inside the array."""
    if not (isinstance(texels, types.Array) and texels.ndim == 1
            and texels.dtype in (types.float32, types.uint8)):
        return None
    sig = types.UniTuple(types.float32, 4)(texels, *([types.uint64] * 4), *([types.float32] * 5))
    as_bytes = texels.dtype == types.uint8

    def codegen(context, builder, signature, args):
        data = context.make_array(signature.args[0])(context, builder, args[0]).data
        f4 = ir.VectorType(ir.FloatType(), 4)
        lane = ir.IntType(32)

        def splat(x):
            v = builder.insert_element(ir.Constant(f4, ir.Undefined), x, ir.Constant(lane, 0))
            return builder.shuffle_vector(v, ir.Constant(f4, ir.Undefined), ir.Constant(ir.VectorType(lane, 4), [0] * 4))

        acc = None
        for q, w in zip(args[1:5], args[5:9]):
            if as_bytes:
                four = builder.bitcast(builder.gep(data, [q]), ir.VectorType(ir.IntType(8), 4).as_pointer())
                texel = builder.uitofp(builder.load(four, align=1), f4)
            else:
                texel = builder.load(builder.bitcast(builder.gep(data, [q]), f4.as_pointer()), align=4)
            term = builder.fmul(splat(w), texel)
            acc = term if acc is None else builder.fadd(acc, term)
        acc = builder.fmul(acc, splat(args[9]))
        return context.make_tuple(builder, signature.return_type,
                                  [builder.extract_element(acc, ir.Constant(lane, k)) for k in range(4)])

    return sig, codegen


@inlined
def _inner_footprint(table, at, ch, u, v):
    """The bilinear footprint of (u, v) on the level whose `LEVEL_TABLE` entry starts at `at`:
    (inside: its 2x2 texels lie in the level after the wrap masks, the element offset of its
    first texel, the offset of the row below it, ax, ay), as `_sample_level` computes them."""
    w = table[at]
    h = table[at + 1]
    x = u * np.float32(w) - np.float32(0.5)
    y = v * np.float32(h) - np.float32(0.5)
    fx = np.floor(x)
    fy = np.floor(y)
    ix = np.int64(fx) & table[at + 3]
    iy = np.int64(fy) & table[at + 4]
    inside = ix >= 0 and iy >= 0 and ix + 1 < w and iy + 1 < h
    return inside, table[at + 2] + (iy * w + ix) * ch, w * ch, x - fx, y - fy


@inlined
def _inner_blend(texels, q, row, ch, ax, ay, scale):
    """`_blend_texels` of the footprint at element offset q (row: the offset to the row below), all
    four elements of each texel read as vectors; (r, 0, 0, 1) for the channels a texture lacks."""
    one = np.float32(1.0)
    c = np.uint64(ch)
    q = np.uint64(q)
    below = q + np.uint64(row)
    r, g, b, a = _blend_texel_vectors(texels, q, q + c, below, below + c, (one - ax) * (one - ay), ax * (one - ay),
                                      (one - ax) * ay, ax * ay, scale)
    return (r, g if ch > 1 else np.float32(0.0), b if ch > 2 else np.float32(0.0), a if ch > 3 else one)


@inlined
def sample_lod(texels, info, params, u, v, level, blend):
    """Filtered RGBA (float32 4-tuple) at (u, v) on mip `level` (int32), blended by `blend` toward
    the next (GL's LINEAR_MIPMAP_LINEAR), `params` = sampler_params(info), as `mip_lod` gives them.
    Nearest and bilinear textures read level 0 (their level and blend are 0). A NaN or huge
    coordinate samples (0, 0) rather than misbehaving; a level outside the chain reads its nearest
    end, unblended.

    `inlined`: numba compiles it once and LLVM copies it into each of a shader's reads (numba's
    own inlining, into the surface program's four reads, doubled that kernel's compile). The
    common case, filtered footprints that lie inside their levels, is computed here from the
    levels' integer table and with four channels a vector operation; the rest (nearest filtering,
    footprints across a clamped edge or a border, the array's last texels) is `_sample_lod_any`'s.
    Both give the same bits."""
    filt, ch, _, _, scale, top = params
    uf = np.float32(u)
    vf = np.float32(v)
    table = info.view(np.int64)
    first = INFO_HEADER + INFO_LEVEL_STRIDE * (np.int64(top) + 1)
    n = np.int64(texels.shape[0])
    # (every read is checked against the arrays' sizes: whatever the info says, the table reads
    # and the vector loads stay inside them)
    if filt != 0 and not (_is_bad(uf) or _is_bad(vf)) and first + LEVEL_TABLE * (top + 1) <= table.shape[0]:
        at = min(max(np.int64(level), 0), np.int64(top))
        inside, q, row, ax, ay = _inner_footprint(table, first + LEVEL_TABLE * at, ch, uf, vf)
        if inside and q >= 0 and q + row + ch + 4 <= n:
            a = _inner_blend(texels, q, row, ch, ax, ay, scale)
            if blend == np.float32(0.0) or at >= top:
                return a
            inside, q, row, ax, ay = _inner_footprint(table, first + LEVEL_TABLE * (at + 1), ch, uf, vf)
            if inside and q >= 0 and q + row + ch + 4 <= n:
                b = _inner_blend(texels, q, row, ch, ax, ay, scale)
                g = np.float32(1.0) - blend
                return (g * a[0] + blend * b[0], g * a[1] + blend * b[1], g * a[2] + blend * b[2],
                        g * a[3] + blend * b[3])
    return _sample_lod_any(texels, info, params, u, v, level, blend)


@refcount_free
def _sample_lod_any(texels, info, params, u, v, level, blend):
    """`sample_lod` for any filter, wrap and footprint, texel by texel."""
    u = np.float32(u)
    v = np.float32(v)
    if _is_bad(u) or _is_bad(v):
        u = np.float32(0.0)
        v = np.float32(0.0)
    top = np.int64(params[5])
    at = min(max(np.int64(level), 0), top)
    a = _sample_level(texels, info, params, at, u, v, np.bool_(params[0] != 0))
    if blend == np.float32(0.0) or at >= top:
        return a
    b = _sample_level(texels, info, params, at + 1, u, v, np.bool_(True))
    g = np.float32(1.0) - blend
    return (g * a[0] + blend * b[0], g * a[1] + blend * b[1], g * a[2] + blend * b[2], g * a[3] + blend * b[3])


@refcount_free
def sample(texels, info, u, v, dudx, dvdx, dudy, dvdy):
    """Filtered RGBA (float32 4-tuple) at (u, v), given the screen-space derivatives of (u, v):
    `sample_lod` at `mip_lod` of them (level 0 for nearest and bilinear textures)."""
    params = sampler_params(info)
    level = np.int32(0)
    blend = np.float32(0.0)
    if params[0] == 2:
        level, blend = mip_lod(np.float32(info[INFO_HEADER]), np.float32(info[INFO_HEADER + 1]), params[5],
                               dudx, dvdx, dudy, dvdy)
    return sample_lod(texels, info, params, u, v, level, blend)


@inlined
def texture(sampler, s, t):
    """A shader's texture read (softgfx.shader): `sample_lod` of the sampler's texture at (s, t).

    A sampler is (texels, info, sampler_params(info), level, blend): the generated kernels decode a
    texture's header once for a run of fragments, and pick the mip levels of a run's fragments for
    the uv varying's derivatives in one loop per texture (`mip_lods`)."""
    return sample_lod(sampler[0], sampler[1], sampler[2], s, t, sampler[3], sampler[4])
