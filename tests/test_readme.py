"""The README's example program runs and draws a lit, textured cube."""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
from PIL import Image

README = Path(__file__).resolve().parent.parent / "README.md"


def hull_distance(points: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Signed distance (pixels, > 0 inside) of each (xs, ys) from the convex hull of `points`."""
    pts = sorted(map(tuple, points))

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and (out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - \
                    (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]) <= 0:
                out.pop()
            out.append(p)
        return out
    hull = half(pts)[:-1] + half(pts[::-1])[:-1]   # counter-clockwise
    d = np.full(xs.shape, np.inf)
    for (x0, y0), (x1, y1) in zip(hull, hull[1:] + hull[:1]):
        length = np.hypot(x1 - x0, y1 - y0)
        d = np.minimum(d, ((x1 - x0) * (ys - y0) - (y1 - y0) * (xs - x0)) / length)
    return d


def test_readme_example_draws_a_cube(tmp_path):
    """The cube's silhouette is where its projected corners say (to a pixel), the background is
    the clear colour everywhere else, and both colours of the checker show on it."""
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    scope = {}
    try:
        exec(compile(code, "README.md example", "exec"), scope)
    finally:
        os.chdir(cwd)
    img = np.asarray(Image.open(tmp_path / "cube.png")).astype(np.int16)
    assert img.shape == (240, 320, 3)
    # The cube's corners through the example's own matrices, to window pixels (row 0 at the top).
    corners = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    mvp = scope["proj"].astype(np.float64) @ scope["view"].astype(np.float64) @ scope["model"].astype(np.float64)
    clip = corners @ mvp.T
    ndc = clip[:, :2] / clip[:, 3:]
    win = np.c_[(ndc[:, 0] + 1) / 2 * 320, (1 - (ndc[:, 1] + 1) / 2) * 240]
    ys, xs = np.mgrid[0:240, 0:320] + 0.5
    d = hull_distance(win, xs, ys)
    clear = np.floor(np.array([0.05, 0.05, 0.1]) * 255 + 0.5)
    background = (img == clear).all(-1)
    assert background[d < -1.5].all(), "something drawn outside the cube's silhouette"
    assert not background[d > 1.5].any(), "a hole in the cube"
    assert (d > 1.5).sum() > 5000
    # The checker: albedo (c, 0.5 + 0.5 c, 1) with c = 0 or 1, so red well below blue and red near blue.
    face = img[d > 1.5]
    dark_red = face[:, 0] < 0.5 * face[:, 2]
    assert 0.2 < dark_red.mean() < 0.8, dark_red.mean()


def test_readme_scene_example_equals_drawing_each_frame_afresh(tmp_path):
    """The README's scene loop after its cube example: each execute redraws a part of the picture
    (not all of it, not none) and gives the bytes of drawing that frame from nothing."""
    from softgfx.pipeline import Pipeline
    from softgfx.targets import Framebuffer
    first, second = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)[:2]
    cwd = os.getcwd()
    os.chdir(tmp_path)
    scope = {}
    try:
        exec(compile(first, "README.md example", "exec"), scope)
        exec(compile(second, "README.md scene example", "exec"), scope)
    finally:
        os.chdir(cwd)
    damage, fb = scope["damage"], scope["fb"]
    assert damage is not None and 0 < damage.sum() < damage.size
    fresh = Framebuffer.create(320, 240, colors=2)
    Pipeline(incremental=False).execute(fresh, scope["scene"])
    for got, want in zip(fb.colors, fresh.colors):
        assert np.array_equal(got.read_array(), want.read_array())
