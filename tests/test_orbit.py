"""The orbit scene (softgfx.orbit) and `python -m bench --scene orbit`."""
from __future__ import annotations

import numba
import numpy as np
import pytest

from bench import cli
from softgfx.orbit import OrbitScene
from softgfx.pipeline import Pipeline
from softgfx.texture import Texture

W, H = 160, 90


def _frame(k: int, threads: int | None = None, incremental: bool = True, **swap) -> np.ndarray:
    scene = OrbitScene(W, H, Pipeline(incremental=incremental, tile_size=32))
    for name, tex in swap.items():
        setattr(scene, name, tex)
    before = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(threads)
    try:
        return scene.frame(k).colors[0].to_rgb8()
    finally:
        numba.set_num_threads(before)


def test_the_orbit_scene_is_large_and_the_same_bytes_on_any_thread_count():
    assert OrbitScene(W, H).triangles >= 50_000
    one = _frame(3, threads=1)
    assert np.array_equal(one, _frame(3, threads=2))
    assert np.array_equal(one, _frame(3, threads=2, incremental=False))


def test_the_camera_moves_so_that_most_pixels_change():
    a, b = _frame(0), _frame(20)
    changed = (a != b).any(-1)
    assert changed.mean() > 0.5


def test_shadows_and_the_normal_map_show():
    lit = _frame(0)
    no_shadow = Texture(np.ones((1, 1), np.float32), filter="nearest", wrap="clamp_to_border",
                        border=(1.0, 0.0, 0.0, 1.0), name="no shadow")
    flat = Texture(np.full((4, 4, 3), (0.5, 0.5, 1.0), np.float32), name="flat")
    unshadowed = _frame(0, shadow_map=no_shadow)
    unbumped = _frame(0, normal_map=flat)
    # The shadow darkens some pixels and brightens none.
    darker = (unshadowed.astype(int) - lit.astype(int)).sum(-1)
    assert (darker > 30).sum() > 200 and (darker >= -3).all()
    assert (np.abs(unbumped.astype(int) - lit.astype(int)).sum(-1) > 10).sum() > 1000


def test_bench_scene_orbit_prints_its_table(capsys, tmp_path):
    out = tmp_path / "orbit.json"
    assert cli.main(["--scene", "orbit", "--sizes", "64x36", "--threads", "1", "--frames", "2", "--warmup", "1",
                     "--in-process", "--json", str(out)]) == cli.EXIT_OK
    text = capsys.readouterr().out
    for row in ("shadow (depth map from the light)", "frame, units of the 1t latency reference",
                "Python-side (outside kernels)", "kernel calls (from Python)", "fragment", "pixels shaded"):
        assert row in text, row
    assert "64x36 1t" in text and out.exists()


@pytest.mark.parametrize("flag", [["--window", "5"], ["--seed", "3"], ["--sweep"]])
def test_bench_scene_orbit_rejects_the_flights_options(flag, capsys):
    assert cli.main(["--scene", "orbit", *flag]) == cli.EXIT_USAGE
    assert "not --scene orbit" in capsys.readouterr().err
