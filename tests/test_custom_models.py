"""Swapped-in OBJ models: fitted to the original's extents, missing maps replaced by the material's
scalars, and the warnings a player sees, one line each."""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

from game.render.custom_models import fit_model, load_custom_model
from softgfx.mesh import MeshData
from softgfx.obj import ObjWarning

ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent


def box_obj(path, lo, hi, mtl: str | None = None, material: str = "hull"):
    """An OBJ of the box [lo, hi] (12 triangles, outward), optionally with a material library."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = [(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    lines = []
    if mtl is not None:
        (path.parent / "m.mtl").write_text(mtl)
        lines += ["mtllib m.mtl", f"usemtl {material}"]
    lines += [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in v]
    lines += [f"f {a} {b} {c} {d}" for a, b, c, d in quads]
    path.write_text("\n".join(lines) + "\n")
    return path


def texel(texture) -> tuple:
    """The one value of a flat (1x1) texture."""
    assert texture.width == 1 and texture.height == 1, texture
    return tuple(float(c) for c in texture.texels[:texture.channels])


# ------------------------------------------------------------------------ fitting

@pytest.mark.parametrize("units", [1e-3, 0.0254, 1.0, 37.5, 1e4])
def test_a_ship_of_any_units_is_fitted_to_the_originals_extent(tmp_path, units):
    # The original ship's proportions (549 x 178 x 757), in other units, around its own origin.
    lo = np.array([-274.5, -60.0, -300.0]) * units
    hi = np.array([274.5, 118.0, 457.0]) * units
    parts = load_custom_model(box_obj(tmp_path / "ship.obj", lo, hi), "ship")
    p = parts[0][0].attributes[:, :3].astype(np.float64)
    np.testing.assert_allclose(np.ptp(p, axis=0), [549.0, 178.0, 757.0], rtol=1e-5)
    # The origin is the model's own pivot: kept where the model put it.
    np.testing.assert_allclose(p.min(axis=0), [-274.5, -60.0, -300.0], rtol=1e-5)


def test_the_originals_own_scale_comes_out_exactly(tmp_path):
    """A ship already 757 units long (the original's OBJ) is left at exactly its scale."""
    lo, hi = np.array([-274.5, -89.0, -378.5]), np.array([274.5, 89.0, 378.5])
    md = MeshData.build(*_box_arrays(lo, hi))
    fitted = fit_model(md, "ship")
    assert np.array_equal(fitted.positions, md.positions.astype(np.float32))


def _box_arrays(lo, hi):
    v = np.array([(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    return v, np.array(tris)


def test_a_model_away_from_its_origin_is_centred_first():
    lo, hi = np.array([10.0, 20.0, 30.0]), np.array([12.6, 22.2, 32.6])
    fitted = fit_model(MeshData.build(*_box_arrays(lo, hi)), "hologram")
    p = fitted.positions.astype(np.float64)
    np.testing.assert_allclose(np.ptp(p, axis=0), [2.6, 2.2, 2.6], rtol=1e-5)
    np.testing.assert_allclose((p.min(axis=0) + p.max(axis=0)) / 2, 0.0, atol=1e-5)
    # One corner on the origin counts as holding it: that model keeps its pivot.
    corner = fit_model(MeshData.build(*_box_arrays(np.zeros(3), np.array([2.6, 2.2, 2.6]))), "hologram")
    np.testing.assert_allclose(corner.positions.min(axis=0), 0.0, atol=1e-7)


def test_a_bust_is_fitted_by_height_and_an_asteroid_to_a_unit_radius(tmp_path):
    bust = load_custom_model(box_obj(tmp_path / "bust.obj", (-13.0, -9.0, -13.0), (13.0, 13.0, 13.0)),
                             "hologram")
    p = bust[0][0].attributes[:, :3].astype(np.float64)
    np.testing.assert_allclose(np.ptp(p, axis=0), [2.6, 2.2, 2.6], rtol=1e-5)
    rock = load_custom_model(box_obj(tmp_path / "rock.obj", (5.0, 5.0, 5.0), (7.0, 9.0, 6.0)), "asteroid")
    q = rock[0][0].attributes[:, :3].astype(np.float64)
    assert np.linalg.norm(q, axis=1).max() == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("kind,lo,hi", [("ship", (-1, -1, 2), (1, 1, 2)), ("hologram", (-1, 0, -1), (1, 0, 1)),
                                        ("asteroid", (3, 3, 3), (3, 3, 3))])
def test_a_model_with_nothing_to_fit_is_refused_by_name(tmp_path, kind, lo, hi):
    path = box_obj(tmp_path / "flat.obj", lo, hi)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match=r"flat\.obj"):
            load_custom_model(path, kind)


# ------------------------------------------------------------------------ missing maps

def test_missing_maps_fall_back_to_the_materials_scalars(tmp_path):
    mtl = ("newmtl hull\nKd 0.2 0.4 0.6\nKs 0.7 0.7 0.7\nmap_Kd gone_albedo.png\n"
           "map_Ks gone_spec.png\nmap_Ke gone_glow.png\nmap_Bump gone_normal.png\n")
    with pytest.warns(ObjWarning):
        ((_, tex),) = load_custom_model(box_obj(tmp_path / "s.obj", (-1, -1, -1), (1, 1, 1), mtl), "ship")
    assert texel(tex["albedo"]) == pytest.approx((0.2, 0.4, 0.6))
    assert texel(tex["specular"]) == pytest.approx((0.7, 0.7, 0.7))
    assert texel(tex["emissive"]) == (0.0, 0.0, 0.0)           # Ke absent: no emission
    assert texel(tex["normal"]) == (0.5, 0.5, 1.0)             # the flat normal


def test_an_emission_colour_without_a_map_glows_that_colour(tmp_path):
    for mtl in ("newmtl hull\nKe 0.1 0.5 0.9\n", "newmtl hull\nmap_Ke nowhere.png\nKe 0.1 0.5 0.9\n"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ObjWarning)
            ((_, tex),) = load_custom_model(box_obj(tmp_path / "k.obj", (-1, -1, -1), (1, 1, 1), mtl), "ship")
        assert texel(tex["emissive"]) == pytest.approx((0.1, 0.5, 0.9)), mtl


def test_a_map_that_loads_is_used(tmp_path):
    from PIL import Image
    Image.fromarray(np.full((4, 4, 3), 255, np.uint8)).save(tmp_path / "white.png")
    mtl = "newmtl hull\nKe 0 0 0\nmap_Ke white.png\n"
    ((_, tex),) = load_custom_model(box_obj(tmp_path / "w.obj", (-1, -1, -1), (1, 1, 1), mtl), "ship")
    assert tex["emissive"].width == 4 and tex["emissive"].texels.min() == 1.0


def test_the_warning_names_the_file_line_map_and_stand_in(tmp_path):
    mtl = "newmtl hull\nmap_Ke glow.png\nKe 0 0 0\n\nnewmtl glass\nKd 0.1 0.2 0.3\nmap_Kd tint.png\n"
    (tmp_path / "m.mtl").write_text(mtl)
    from softgfx.obj import load_mtl
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        load_mtl(tmp_path / "m.mtl")
    messages = [str(w.message) for w in record if issubclass(w.category, ObjWarning)]
    where = str(tmp_path / "m.mtl")
    assert messages == [
        f"{where}:2: map_Ke {str(tmp_path / 'glow.png')!r} not found; using Ke (0, 0, 0): no emission",
        f"{where}:7: map_Kd {str(tmp_path / 'tint.png')!r} not found; using Kd (0.1, 0.2, 0.3)",
    ]


def test_a_player_sees_each_warning_on_one_line(tmp_path):
    """In a fresh process, as the game shows them: one line each on stderr, no source code."""
    box_obj(tmp_path / "s.obj", (-1, -1, -1), (1, 1, 1),
            "newmtl hull\nmap_Ke glow.png\nmap_Bump bumps.png\n")
    script = textwrap.dedent(f"""
        from game import user_warnings
        user_warnings.install()
        from softgfx.obj import load_obj
        load_obj({str(tmp_path / 's.obj')!r})
        import warnings
        warnings.warn("something internal", DeprecationWarning)   # not user-facing
    """)
    (tmp_path / "play.py").write_text(script)
    run = subprocess.run([sys.executable, "-W", "always::DeprecationWarning", str(tmp_path / "play.py")], cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    lines = run.stderr.splitlines()
    # Python's own format for other warnings (category, then the source line under it).
    assert lines[-2].endswith("DeprecationWarning: something internal") and "warnings.warn" in lines[-1]
    assert lines[:-2] == [
        f"spaceflight: warning: {tmp_path / 'm.mtl'}:2: map_Ke {str(tmp_path / 'glow.png')!r} not found; "
        "using Ke (0, 0, 0): no emission",
        f"spaceflight: warning: {tmp_path / 'm.mtl'}:3: map_Bump {str(tmp_path / 'bumps.png')!r} not found; "
        "using a flat normal map",
    ], run.stderr


def test_installing_twice_keeps_one_hook():
    from game import user_warnings
    with warnings.catch_warnings():
        user_warnings.install()
        hook = warnings.showwarning
        user_warnings.install()
        assert warnings.showwarning is hook


def test_the_game_prints_a_models_missing_maps_on_one_line_each(tmp_path):
    """End to end: `python -m game --headless --ship-obj ...` with an MTL whose maps are missing."""
    box_obj(tmp_path / "s.obj", (-2, -1, -3), (2, 1, 3), "newmtl hull\nKd 0.6 0.6 0.6\nmap_Kd hull.png\n")
    run = subprocess.run([sys.executable, "-m", "game", "--headless", "--frames", "1", "--internal-size", "48x27",
                          "--out", str(tmp_path / "f.png"), "--ship-obj", str(tmp_path / "s.obj")],
                         cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    warned = [line for line in run.stderr.splitlines() if "hull.png" in line]
    assert warned == [f"spaceflight: warning: {tmp_path / 'm.mtl'}:3: map_Kd {str(tmp_path / 'hull.png')!r} "
                      "not found; using Kd (0.6, 0.6, 0.6)"], run.stderr
    assert "warnings.warn" not in run.stderr and "ObjWarning" not in run.stderr
    assert (tmp_path / "f.png").is_file()
