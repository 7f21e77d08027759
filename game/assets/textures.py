"""Procedural textures for SpaceFlight: moon ground, asteroid rock, starry sky, explosions, HUD.

Every texture is a float32 numpy array of shape (H, W, C) with values in [0, 1], stored the way GL
receives it: row 0 is v = 0 (the bottom of the picture as a viewer sees it). To look at one as an
image, flip it: ``Image.fromarray((tex[::-1] * 255).astype(np.uint8))``.

Why it is built this way:
- Deterministic by construction: all randomness comes from ``np.random.default_rng(seed)`` (split
  into independent streams with ``Generator.spawn``, so one feature's draws never shift another's),
  and the arrays are computed with element-wise +, -, *, /, sqrt, floor, min and max only. Those are
  exactly rounded in IEEE arithmetic, so the bytes are the same on any CPU, whichever SIMD path
  numpy picks; no exp/pow/sin (whose vectorised versions may differ in the last bit), no BLAS and
  no sums whose order could change.
- Tileable where the texture repeats: the noise lattices are periodic and the craters are drawn
  with wrapped indices, so the ground continues seamlessly across its edges.
- Vectorised: value noise is interpolated separably (one axis, then the other), so an octave costs
  a few passes over the output; features such as craters and bright stars touch only their patch.
"""
from __future__ import annotations

import numpy as np

from softgfx.normalmap import normal_map_from_height

EXPLOSION_COLUMNS = 8
EXPLOSION_ROWS = 8
EXPLOSION_FRAMES = EXPLOSION_COLUMNS * EXPLOSION_ROWS

_F32 = np.float32


# --------------------------------------------------------------------------------------------
# Small building blocks
# --------------------------------------------------------------------------------------------

def _smoothstep(edge0, edge1, x):
    """GLSL smoothstep: 0 below edge0, 1 above edge1 (edge0 > edge1 gives the falling version)."""
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _smin(a, b, k):
    """Polynomial smooth minimum of a and b, blending over a band of width k."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b * (1.0 - h) + a * h - k * h * (1.0 - h)


def _smax(a, b, k):
    return -_smin(-a, -b, k)


def _normalize01(a: np.ndarray) -> np.ndarray:
    """Rescale to exactly [0, 1] (min and max are order independent, so this is reproducible)."""
    lo, hi = a.min(), a.max()
    return ((a - lo) / max(float(hi - lo), 1e-12)).astype(_F32)


def _bspline_weights(t: np.ndarray):
    """Uniform cubic B-spline weights of the 4 lattice values around a point at fraction t.

    The B-spline is C2, so value noise built with it has smooth slopes (no creases at lattice
    lines), which matters because the normal maps are derived from the height's slopes.
    """
    t2 = t * t
    t3 = t2 * t
    w0 = (1.0 - t) * (1.0 - t) * (1.0 - t) / 6.0
    w1 = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0
    w2 = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0
    w3 = t3 / 6.0
    return w0, w1, w2, w3


def _interp_axis(lattice: np.ndarray, coords: np.ndarray, axis: int) -> np.ndarray:
    """Sample a periodic lattice along one axis at coordinates given in lattice cells.

    coords is 1-D; the result has len(coords) entries along ``axis``. Periodic: coordinate c and
    c + n (n = the lattice's length along the axis) give the same value.
    """
    n = lattice.shape[axis]
    c = np.asarray(coords, dtype=np.float64)
    base = np.floor(c)
    t = (c - base).astype(_F32)
    i = base.astype(np.int64)
    shape = [1] * lattice.ndim
    shape[axis] = len(c)
    out = None
    for k, w in enumerate(_bspline_weights(t)):
        term = np.take(lattice, (i + (k - 1)) % n, axis=axis)  # a fresh array: scale in place
        term *= w.reshape(shape)
        if out is None:
            out = term
        else:
            out += term
    return out


def _periodic_noise(lattice: np.ndarray, ys: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """Value noise from a (cells_y, cells_x) lattice on the grid of points ys x xs (cell units)."""
    return _interp_axis(_interp_axis(lattice, xs, axis=1), ys, axis=0)


def _fbm(rng: np.random.Generator, height: int, width: int, cells: tuple[int, int],
         octaves: int, gain: float = 0.5) -> np.ndarray:
    """Tileable fractal value noise of shape (height, width), roughly in [0, 1].

    Octave o has a lattice of cells * 2**o cells (it repeats exactly once across the image), a
    random shift and amplitude gain**o. Octaves finer than the pixel grid are skipped; their
    lattices come last, so the coarser octaves are the same at any resolution.
    """
    cy, cx = cells
    out = np.zeros((height, width), _F32)
    total = 0.0
    amp = 1.0
    for o in range(octaves):
        ny, nx = cy << o, cx << o
        if ny > height or nx > width:
            break
        lattice = rng.random((ny, nx), dtype=_F32)
        # A random shift per octave keeps the octaves' lattice lines apart (aligned, they would
        # add up to a visible grid); a shift of a periodic lattice is still periodic.
        shift_y, shift_x = rng.random(2) * (ny, nx)
        ys = np.arange(height) * (ny / height) + shift_y
        xs = np.arange(width) * (nx / width) + shift_x
        out += _F32(amp) * _periodic_noise(lattice, ys, xs)
        total += amp
        amp *= gain
    return out / _F32(total)


def _wrapped_patch(cy: float, cx: float, radius: float, height: int, width: int):
    """Row/column indices (wrapped) and offsets from (cy, cx) of the square patch around a point.

    The patch is capped below the texture size, so no texel appears in it twice.
    """
    r = min(int(np.ceil(radius)) + 1, (min(height, width) - 2) // 2)
    iy = np.arange(int(np.floor(cy)) - r, int(np.floor(cy)) + r + 2)
    ix = np.arange(int(np.floor(cx)) - r, int(np.floor(cx)) + r + 2)
    dy = (iy + 0.5 - cy).astype(_F32)[:, None]
    dx = (ix + 0.5 - cx).astype(_F32)[None, :]
    return np.ix_(iy % height, ix % width), dy, dx


def _rgba(rgb, alpha: np.ndarray) -> np.ndarray:
    """A C-contiguous float32 (H, W, 4) image from a colour (anything broadcasting to (H, W, 3))."""
    out = np.empty(alpha.shape + (4,), _F32)
    out[..., :3] = rgb
    out[..., 3] = alpha
    return out


def _check_size(name: str, value, minimum: int = 8) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value}")
    return int(value)


# --------------------------------------------------------------------------------------------
# Moon ground
# --------------------------------------------------------------------------------------------

def _crater_profile(d: np.ndarray, rim_width: float, floor: float) -> np.ndarray:
    """Height of a crater at distance d (in crater radii): a bowl, a raised rim, a flat floor.

    The bowl is d^2 - 1, the rim a parabola that reaches zero at 1 + rim_width; the smooth min of
    the two makes the rim crest, the smooth max with ``floor`` flattens the bottom. 0 far away.
    """
    cavity = d * d - 1.0
    outside = np.minimum(d - (1.0 + rim_width), 0.0)
    rim = (0.35 / (rim_width * rim_width)) * outside * outside
    return _smax(_smin(cavity, rim, 0.3), floor, 0.25)


def make_moon_ground(seed: int = 0, size: int = 1024) -> dict[str, np.ndarray]:
    """A cratered, tileable grey moon surface.

    Returns {'albedo': (size, size, 3), 'height': (size, size), 'normal': (size, size, 3)}, all
    float32 in [0, 1]. Regolith is fractal value noise; on top lie 1400 craters whose radii follow
    a power law (cumulative count ~ r^-4/3: many small, a few large) with raised rims, flat
    floors darker or lighter than their surroundings; young ones carry a bright ejecta blanket.
    Craters are placed in texture fractions, so a smaller size is the same surface, less detailed.
    """
    size = _check_size("size", size, 16)
    rng_relief, rng_tone, rng_craters, rng_grain = np.random.default_rng(seed).spawn(4)

    # Heights are in texels (a crater of radius r is ~0.3 r deep), so slopes are geometric and
    # the normal map looks the same at any size; px scales the regolith relief with the size.
    px = size / 1024.0
    relief = _fbm(rng_relief, size, size, (4, 4), 9, gain=0.55)
    height = (relief - 0.5) * _F32(40.0 * px)
    maria = _fbm(rng_tone, size, size, (3, 3), 4, gain=0.5)
    tone = 0.50 + 0.55 * (_smoothstep(0.38, 0.62, maria) - 0.5) * 0.5
    tone = tone.astype(_F32)

    # Radii r = r_min * s^(-3/4) with s uniform in [s_min, 1]: cumulative count ~ r^(-4/3),
    # from r_min up to r_min * s_min^(-3/4) (about 60 r_min). sqrt only, so exactly reproducible.
    count = 1400
    r_min, s_min = 0.002, 0.004  # r_min as a fraction of the texture size
    s = s_min + (1.0 - s_min) * rng_craters.random(count)
    radius = r_min / (np.sqrt(s) * np.sqrt(np.sqrt(s)))
    centre_y = rng_craters.random(count) * size
    centre_x = rng_craters.random(count) * size
    rim_width = 0.25 + 0.35 * rng_craters.random(count)
    floor = -0.45 - 0.35 * rng_craters.random(count)
    depth_ratio = 0.12 + 0.1 * rng_craters.random(count)
    floor_tone = -0.09 + 0.15 * rng_craters.random(count)
    young = rng_craters.random(count) < 0.12
    # Big craters first, so small (younger) ones are cut into them, not erased by them.
    # Python floats from here on: numpy float64 scalars would promote the float32 patches.
    craters = zip(radius.tolist(), centre_y.tolist(), centre_x.tolist(), rim_width.tolist(),
                  floor.tolist(), depth_ratio.tolist(), floor_tone.tolist(), young.tolist())
    for rad, cy, cx, rim_w, floor_k, depth_k, tone_k, young_k in sorted(
            craters, key=lambda c: -c[0]):
        r = rad * size
        if r < 1.0:
            continue
        reach = (2.4 if young_k else 1.0 + rim_w) * r
        idx, dy, dx = _wrapped_patch(cy, cx, reach, size, size)
        d = np.sqrt(dy * dy + dx * dx) * _F32(1.0 / r)
        shape = _crater_profile(d, rim_w, floor_k)
        erase = _F32(0.85) * _smoothstep(1.15, 0.6, d)
        height[idx] = height[idx] * (1.0 - erase) + shape * _F32(depth_k * 2.0 * r)
        inside = _smoothstep(0.95, 0.55, d)
        t = tone[idx] + _F32(tone_k) * inside
        if young_k:
            t = t + _F32(0.08) * _smoothstep(2.4, 1.0, d) * (1.0 - inside)
        tone[idx] = t

    grain = _fbm(rng_grain, size, size, (64, 64), 3, gain=0.6)
    speck = rng_grain.random((size, size), dtype=_F32)
    tone = tone * (0.85 + 0.3 * grain) + (speck - 0.5) * 0.06
    albedo = np.clip(tone, 0.0, 1.0)[..., None] * np.array([1.0, 0.985, 0.96], _F32)

    normal = normal_map_from_height(height, 1.0, wrap=True)  # heights are in texels already
    return {"albedo": np.clip(albedo, 0.0, 1.0).astype(_F32),
            "height": _normalize01(height),
            "normal": normal}


# --------------------------------------------------------------------------------------------
# Asteroid rock
# --------------------------------------------------------------------------------------------

def _worley_edges(rng: np.random.Generator, size: int, cells: int,
                  warp_y: np.ndarray, warp_x: np.ndarray) -> np.ndarray:
    """Distance to the nearest Voronoi cell border (F2 - F1, in cells) on a periodic cell grid.

    One random feature point per cell; each pixel looks at the 3x3 neighbouring cells. The pixel
    positions are offset by (warp_y, warp_x) cells, which bends the straight borders into cracks.
    """
    points = rng.random((cells, cells, 2))
    coord = (np.arange(size) + 0.5) * (cells / size)
    py = coord[:, None] + warp_y
    pxl = coord[None, :] + warp_x
    cy = np.floor(py).astype(np.int64)
    cx = np.floor(pxl).astype(np.int64)
    f1 = np.full((size, size), np.inf)
    f2 = np.full((size, size), np.inf)
    for oy in (-1, 0, 1):
        for ox in (-1, 0, 1):
            ny, nx = cy + oy, cx + ox
            pt = points[ny % cells, nx % cells]
            ddy = ny + pt[..., 0] - py
            ddx = nx + pt[..., 1] - pxl
            d = np.sqrt(ddy * ddy + ddx * ddx)
            f2 = np.where(d < f1, f1, np.minimum(f2, d))
            f1 = np.minimum(f1, d)
    return (f2 - f1).astype(_F32)


def _soften(a: np.ndarray) -> np.ndarray:
    """Average of a texel and its 4 neighbours (wrapping), to round single-texel speckles."""
    total = a + np.roll(a, 1, 0) + np.roll(a, -1, 0) + np.roll(a, 1, 1) + np.roll(a, -1, 1)
    return total * _F32(0.2)


def make_asteroid_rock(seed: int = 0, size: int = 512) -> dict[str, np.ndarray]:
    """Tileable grey-brown rock with speckles and cracks (the shader desaturates it per asteroid).

    Returns {'albedo': (size, size, 3), 'normal': (size, size, 3)}, float32 in [0, 1]. The body is
    fractal noise with pits; cracks are the borders of a warped Voronoi diagram, kept only where a
    low-frequency mask opens them, so they run in a few broken lines rather than a paving pattern.
    """
    size = _check_size("size", size, 16)
    rng_body, rng_warp, rng_cracks, rng_speck, rng_colour = np.random.default_rng(seed).spawn(5)
    body = _fbm(rng_body, size, size, (4, 4), 8, gain=0.6)
    body = np.clip((body - 0.5) * 2.2 + 0.5, 0.0, 1.0)
    warp_y = (_fbm(rng_warp, size, size, (3, 3), 5, gain=0.6) - 0.5) * 1.2
    warp_x = (_fbm(rng_warp, size, size, (3, 3), 5, gain=0.6) - 0.5) * 1.2
    edges = _worley_edges(rng_cracks, size, 7, warp_y, warp_x)
    mask = _fbm(rng_cracks, size, size, (4, 4), 3)
    open_wide = _smoothstep(0.52, 0.62, mask)
    crack = (_smoothstep(0.045, 0.0, edges) * open_wide).astype(_F32)
    edges_fine = _worley_edges(rng_cracks, size, 16, warp_x * 2.0, warp_y * 2.0)
    open_fine = _smoothstep(0.4, 0.3, mask) * _smoothstep(0.5, 0.65, body)
    fine = (_smoothstep(0.05, 0.0, edges_fine) * open_fine).astype(_F32)

    speck = rng_speck.random((size, size), dtype=_F32)
    light = _soften((speck > 0.99).astype(_F32))
    dark = _soften((speck < 0.012).astype(_F32))
    grain = _fbm(rng_speck, size, size, (64, 64), 2)
    pits = _smoothstep(0.3, 0.18, _fbm(rng_speck, size, size, (24, 24), 2))

    height = body - crack * 0.5 - fine * 0.2 - pits * 0.12 + (grain - 0.5) * 0.1
    height = height + light * 0.05 - dark * 0.05
    tint = _fbm(rng_colour, size, size, (2, 2), 3)
    brown = np.array([0.52, 0.42, 0.32], _F32)
    grey = np.array([0.47, 0.46, 0.44], _F32)
    base = grey + (brown - grey) * _smoothstep(0.2, 0.8, tint)[..., None]
    shade = (0.62 + 0.5 * body + 0.25 * (grain - 0.5) - 0.6 * crack - 0.3 * fine - 0.2 * pits
             + 0.45 * light - 0.35 * dark)
    albedo = base * shade[..., None]
    normal = normal_map_from_height(height * _F32(size / 512.0), 40.0, wrap=True)
    return {"albedo": np.clip(albedo, 0.0, 1.0).astype(_F32), "normal": normal}


# --------------------------------------------------------------------------------------------
# Sky
# --------------------------------------------------------------------------------------------

def _star_colour(rng: np.random.Generator, n: int) -> np.ndarray:
    """Star tints between bluish white and warm yellow-white, (n, 3)."""
    cold = np.array([0.78, 0.86, 1.0])
    warm = np.array([1.0, 0.88, 0.70])
    t = rng.random(n)[:, None]
    return cold + (warm - cold) * t


def make_sky(seed: int = 0, size: tuple[int, int] = (2048, 1024)) -> np.ndarray:
    """A dark starry sky, (height, width, 3) float32 in [0, 1]; size is (width, height).

    Mostly near-black, with a faint purple / blue nebula (low-frequency noise), many small stars of
    varied brightness (most of them dim) and a few bright ones with a soft halo. It wraps around
    horizontally and vertically, though the game shows it once on a quad.
    """
    if not isinstance(size, (tuple, list)) or len(size) != 2:
        raise TypeError(f"size must be (width, height), got {size!r}")
    width = _check_size("size[0]", size[0], 16)
    height = _check_size("size[1]", size[1], 16)
    rng_neb, rng_hue, rng_dust, rng_small, rng_bright = np.random.default_rng(seed).spawn(5)
    aspect = max(1, round(width / height))
    cells = (2, 2 * aspect)
    glow = _smoothstep(0.35, 0.8, _fbm(rng_neb, height, width, cells, 7, gain=0.6))
    hue = _smoothstep(0.3, 0.7, _fbm(rng_hue, height, width, cells, 3))
    dust = _smoothstep(0.45, 0.75, _fbm(rng_dust, height, width, (4, 4 * aspect), 5, gain=0.6))
    purple = np.array([0.20, 0.05, 0.26], _F32)
    blue = np.array([0.04, 0.09, 0.26], _F32)
    nebula = purple + (blue - purple) * hue[..., None]
    strength = (glow * glow * (1.0 - 0.6 * dust))[..., None]
    sky = np.array([0.004, 0.004, 0.009], _F32) + nebula * strength * _F32(1.1)
    sky = sky.astype(_F32)

    # Small stars: bilinear splats (sub-pixel positions), brightness mostly dim (u^4).
    n_small = width * height // 180
    ys = rng_small.random(n_small) * height
    xs = rng_small.random(n_small) * width
    u = rng_small.random(n_small)
    bright = 0.06 + 0.9 * u * u * u * u
    colour = _star_colour(rng_small, n_small) * bright[:, None]
    fy, fx = ys - 0.5, xs - 0.5
    y0, x0 = np.floor(fy).astype(np.int64), np.floor(fx).astype(np.int64)
    ty, tx = fy - y0, fx - x0
    for oy, wy in ((0, 1.0 - ty), (1, ty)):
        for ox, wx in ((0, 1.0 - tx), (1, tx)):
            np.add.at(sky, ((y0 + oy) % height, (x0 + ox) % width),
                      (colour * (wy * wx)[:, None]).astype(_F32))

    # A few bright stars: a sharp core and a soft halo, both of compact support.
    n_bright = max(4, width * height // 60000)
    by = rng_bright.random(n_bright) * height
    bx = rng_bright.random(n_bright) * width
    level = 0.5 + 0.5 * rng_bright.random(n_bright)
    halo_radius = (8.0 + 14.0 * rng_bright.random(n_bright)) * (height / 1024.0)
    tints = _star_colour(rng_bright, n_bright)
    for k in range(n_bright):
        reach = halo_radius[k] * 2.5
        idx, dy, dx = _wrapped_patch(by[k], bx[k], reach, height, width)
        q = (dy * dy + dx * dx) / _F32(halo_radius[k] * halo_radius[k])
        window = np.clip(1.0 - q / 6.25, 0.0, 1.0)
        window = window * window
        core = 1.0 / (1.0 + q * 60.0)
        halo = 0.22 / (1.0 + q * 4.0)
        glow_k = ((core * core + halo) * window * _F32(level[k]))[..., None]
        sky[idx] += (glow_k * tints[k].astype(_F32)).astype(_F32)
    return np.clip(sky, 0.0, 1.0).astype(_F32)


# --------------------------------------------------------------------------------------------
# Explosion sprite sheet
# --------------------------------------------------------------------------------------------

# Colour by temperature: smoke, dark red, orange, yellow, white.
_FIRE_T = np.array([0.0, 0.18, 0.42, 0.68, 0.88, 1.0])
_FIRE_RGB = np.array([[0.10, 0.09, 0.085], [0.16, 0.10, 0.08], [0.62, 0.12, 0.03],
                      [1.00, 0.45, 0.06], [1.00, 0.84, 0.35], [1.00, 1.00, 0.92]])


def explosion_frame_uv(k: int) -> tuple[float, float, float, float]:
    """Texture coordinates (u0, v0, u1, v1) of frame k of the explosion sheet, u0 < u1, v0 < v1.

    As a viewer sees the sheet, frame k sits at column k % 8 and row k // 8 counting from the top.
    The array is stored with row 0 = v = 0 (the bottom of the picture), so row r from the top
    spans v in [1 - (r + 1) / 8, 1 - r / 8]; (u0, v0) is the frame's bottom-left corner.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
        raise TypeError(f"frame index must be an int, got {type(k).__name__}")
    if not 0 <= k < EXPLOSION_FRAMES:
        raise ValueError(f"frame index must be in [0, {EXPLOSION_FRAMES}), got {k}")
    col, row = int(k) % EXPLOSION_COLUMNS, int(k) // EXPLOSION_COLUMNS
    u0 = col / EXPLOSION_COLUMNS
    v1 = 1.0 - row / EXPLOSION_ROWS
    return (u0, v1 - 1.0 / EXPLOSION_ROWS, u0 + 1.0 / EXPLOSION_COLUMNS, v1)


def _explosion_frame(lattices, drift, t: float, frame_size: int) -> np.ndarray:
    """One fireball frame at time t in [0, 1] as a viewer sees it, (frame_size, frame_size, 4)."""
    # The ball grows fast, then slows; the noise is scaled with it so billows expand.
    radius = 0.32 + 0.5 * (1.0 - (1.0 - t) * (1.0 - t) * (1.0 - t))
    coord = ((np.arange(frame_size) + 0.5) / frame_size) * 2.0 - 1.0  # [-1, 1]
    r = np.sqrt(coord[:, None] ** 2 + coord[None, :] ** 2).astype(_F32)
    layers = []
    for lattice_set, speed in ((lattices[:4], 1.0), (lattices[4:], -0.7)):
        noise = np.zeros((frame_size, frame_size), _F32)
        total = 0.0
        # The coarsest octave weighs less than the next, so the ball is lumpy but still round.
        for o, (lattice, amp) in enumerate(zip(lattice_set, (0.55, 1.0, 0.6, 0.35))):
            n = lattice.shape[0]
            scale = n * 0.22 / radius
            ys = coord * scale + (drift[o, 0] * speed * t + 0.5) * n
            xs = coord * scale + (drift[o, 1] * speed * t + 0.5) * n
            noise += _F32(amp) * _periodic_noise(lattice, ys, xs)
            total += amp
        # Value noise sums cluster around 0.5; stretch them to use the whole range.
        layers.append(np.clip((noise / _F32(total) - 0.5) * 2.8 + 0.5, 0.0, 1.0))
    shape_noise, heat_noise = layers
    rr = r / _F32(radius)
    # Density: a soft ball whose edge is pushed in and out by the noise; holes open as it ages.
    edge = rr - (shape_noise - 0.5) * _F32(0.65)
    density = _smoothstep(1.0, 0.6, edge)
    density = density * np.clip(1.0 - _F32(t * t * 2.2) * (1.0 - shape_noise), 0.0, 1.0)
    cooling = (1.0 - t) * (1.0 - t) * (1.0 - 0.35 * t)
    core = _smoothstep(1.1, 0.0, rr)
    temperature = density * (0.25 + 0.6 * heat_noise + 0.5 * core) * _F32(1.2 * cooling)
    flash = _F32(max(0.0, 1.0 - t * 9.0)) * _smoothstep(1.3, 0.2, rr)
    temperature = np.clip(temperature + flash, 0.0, 1.0)
    rgb = np.stack([np.interp(temperature, _FIRE_T, _FIRE_RGB[:, c]) for c in range(3)], axis=-1)
    fade = 1.0 - _smoothstep(0.55, 1.0, t)
    # A round transparent margin reaching 0 before the outermost texels, so bilinear filtering
    # never bleeds into the neighbouring frame.
    outer = 1.0 - 2.0 / frame_size
    margin = _smoothstep(outer, outer - 0.14, r)
    opacity = np.clip(density * (0.8 + 0.6 * temperature) * 1.3, 0.0, 1.0)
    alpha = opacity * _F32(fade) * margin
    return _rgba(rgb, alpha)


def make_explosion_sheet(seed: int = 0, frame_size: int = 128, frames: int = 64) -> np.ndarray:
    """An 8x8 sprite sheet of a fireball, (8 * frame_size, 8 * frame_size, 4) RGBA float32.

    Frame k (k < frames <= 64) shows the explosion at time t = k / (frames - 1): it expands and
    cools from white-yellow through orange and red to grey smoke while its alpha fades, reaching 0
    at the last frame. Cells past ``frames`` stay transparent. See explosion_frame_uv for where
    frame k lies in texture space.
    """
    frame_size = _check_size("frame_size", frame_size, 8)
    frames = _check_size("frames", frames, 2)
    if frames > EXPLOSION_FRAMES:
        raise ValueError(f"frames must be at most {EXPLOSION_FRAMES}, got {frames}")
    rng_lattice, rng_drift = np.random.default_rng(seed).spawn(2)
    lattices = [rng_lattice.random((n, n), dtype=_F32) for n in (8, 16, 32, 64) * 2]
    drift = (rng_drift.random((4, 2)) - 0.5) * 0.3
    view = np.zeros((EXPLOSION_ROWS * frame_size, EXPLOSION_COLUMNS * frame_size, 4), _F32)
    for k in range(frames):
        col, row = k % EXPLOSION_COLUMNS, k // EXPLOSION_COLUMNS
        view[row * frame_size:(row + 1) * frame_size, col * frame_size:(col + 1) * frame_size] = \
            _explosion_frame(lattices, drift, k / (frames - 1), frame_size)
    return np.ascontiguousarray(view[::-1])  # storage order: row 0 = v = 0 = bottom


# --------------------------------------------------------------------------------------------
# HUD: crosshair and vignette
# --------------------------------------------------------------------------------------------

def make_crosshair(size: int = 128) -> np.ndarray:
    """A cyan crosshair, (size, size, 4) RGBA float32: a ring and four ticks, transparent elsewhere.

    Shapes are drawn from distance fields, so their edges are anti-aliased over about one pixel.
    """
    size = _check_size("size", size, 16)
    c = ((np.arange(size) + 0.5) / size * 2.0 - 1.0).astype(_F32)  # pixel centres in [-1, 1]
    y, x = c[:, None], c[None, :]
    px = _F32(2.0 / size)  # one pixel in these units
    r = np.sqrt(x * x + y * y)
    ring = np.clip((_F32(0.028) - np.abs(r - _F32(0.55))) / px + 0.5, 0.0, 1.0)
    # Ticks: bars along the axes from 0.3 to 0.85 of the half size, broken by the ring's gap.
    ax, ay = np.abs(x), np.abs(y)
    half_w = _F32(0.022)
    along_x = np.clip((half_w - ay) / px + 0.5, 0, 1) * np.clip(
        (np.minimum(ax - _F32(0.25), _F32(0.92) - ax)) / px + 0.5, 0, 1)
    along_y = np.clip((half_w - ax) / px + 0.5, 0, 1) * np.clip(
        (np.minimum(ay - _F32(0.25), _F32(0.92) - ay)) / px + 0.5, 0, 1)
    dot = np.clip((_F32(0.035) - r) / px + 0.5, 0.0, 1.0)
    alpha = np.maximum.reduce([ring, along_x, along_y, dot]).astype(_F32)
    return _rgba(np.array([0.25, 1.0, 1.0], _F32), alpha)


def make_vignette(width: int, height: int) -> np.ndarray:
    """A red vignette, (height, width, 4) RGBA float32: alpha 0 at the centre, ~0.9 at the corners.

    The game multiplies its alpha by the hit flash. Alpha grows smoothly with the distance from
    the centre (normalised so the corners are at 1), staying clear over the middle of the screen.
    """
    width = _check_size("width", width, 2)
    height = _check_size("height", height, 2)
    y = ((np.arange(height) + 0.5) / height * 2.0 - 1.0).astype(_F32)[:, None]
    x = ((np.arange(width) + 0.5) / width * 2.0 - 1.0).astype(_F32)[None, :]
    d = np.sqrt((x * x + y * y) * _F32(0.5))
    alpha = _F32(0.9) * _smoothstep(_F32(0.25), _F32(1.0), d)
    return _rgba(np.array([1.0, 0.04, 0.02], _F32), alpha)
