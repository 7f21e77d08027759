"""The game's passes: golden images, shading against numpy references, PCF, determinism."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import digest, run_python
from softgfx import shapes
from softgfx import transform as tf
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.targets import Framebuffer
from softgfx.texture import Texture

W, H = 160, 90


@pytest.fixture(scope="module")
def busy_world():
    from game.figures import _world_at
    from game.flight import first_busy_tick
    return _world_at(first_busy_tick())


@pytest.mark.parametrize("view", ["final", "shadow_map", "bright", "no_bloom", "normals", "shadow_factor"])
def test_pass_goldens(golden, busy_world, view):
    from game.render import GameRenderer
    golden.check(f"pass_{view}_{W}x{H}", GameRenderer(W, H, debug_view=view).render(busy_world))


def render(world, **options):
    from game.render import GameRenderer
    return GameRenderer(W, H, **options).render(world).astype(np.int16)


def test_without_shadows_no_pixel_gets_darker(busy_world):
    """Shadows only darken (FXAA off: its blend decisions could move with the edges)."""
    base = render(busy_world, fxaa="off")
    lit = render(busy_world, fxaa="off", shadows=False)
    assert (lit >= base).all(), f"{int((lit < base).any(-1).sum())} pixels got darker without shadows"
    assert ((lit > base).any(-1)).sum() >= 20, "the shadows darkened almost nothing"


def test_without_bloom_no_pixel_gets_brighter(busy_world):
    """The glow is only added; with one blur level it is spread differently, still only added."""
    for fxaa in ("off", "quality"):
        dark = render(busy_world, fxaa=fxaa, bloom=False)
        for levels in (1, 2):
            glow = render(busy_world, fxaa=fxaa, bloom_levels=levels)
            assert (dark <= glow).all(), (fxaa, levels)
            assert ((dark < glow).any(-1)).sum() >= 50, (fxaa, levels)
    assert not np.array_equal(render(busy_world, bloom_levels=1), render(busy_world, bloom_levels=2))


def hologram_boxes(world):
    """The image rows and columns (top row first) of every hologram draw's pixel box."""
    from game.render import GameRenderer
    from softgfx.scene import DRAW, Scene
    r, scene = GameRenderer(W, H), Scene()
    r.record_hologram(scene, world)
    boxes = [r.pipe.prepare(r.fb, c.program, c.mesh, c.uniforms, c.textures, c.state).box
             for c in scene.commands if c.kind == DRAW]
    assert len(boxes) >= 2, "the bust and at least one digit"
    return [(H - y1, H - y0, x0, x1) for x0, y0, x1, y1 in boxes]


def test_without_the_hologram_the_picture_changes_only_inside_its_box(busy_world):
    boxes = hologram_boxes(busy_world)
    inside = np.zeros((H, W), bool)
    for r0, r1, c0, c1 in boxes:
        inside[r0:r1, c0:c1] = True
    assert inside.mean() < 0.5
    # With no bloom and no FXAA, exactly inside the draws' boxes.
    diff = (render(busy_world, fxaa="off", bloom=False) != render(busy_world, fxaa="off", bloom=False,
                                                                   hologram=False)).any(-1)
    assert diff.sum() >= 30 and not (diff & ~inside).any(), np.argwhere(diff & ~inside)[:5].tolist()
    inner = diff.sum()
    # With bloom, within the glow's reach of the boxes. (FXAA's edge search, 28 pixels either way,
    # would take in most of this small picture.)
    from game.render import GameRenderer
    reach = GameRenderer(W, H).post.bloom.reach()
    near = np.zeros((H, W), bool)
    for r0, r1, c0, c1 in boxes:
        near[max(r0 - reach, 0):r1 + reach, max(c0 - reach, 0):c1 + reach] = True
    assert near.mean() < 0.5
    diff = (render(busy_world, fxaa="off") != render(busy_world, fxaa="off", hologram=False)).any(-1)
    assert diff.sum() > inner and not (diff & ~near).any(), np.argwhere(diff & ~near)[:5].tolist()


@pytest.mark.parametrize("mode,radius", [("quality", 1), ("console", 5)])
def test_fxaa_only_blends_neighbours(busy_world, mode, radius):
    """Each pixel FXAA changes ends within the range of the pixels it reads without FXAA (plus
    rounding and the vignette's slope): quality blends with one of the 4 neighbours, console
    takes bilinear samples at most SPAN_MAX / 2 = 4 pixels away. Quality leaves alone every pixel
    whose neighbourhood has no contrast (its early exit). Bloom off: the glow is added after
    FXAA, a different amount at each pixel."""
    off = render(busy_world, fxaa="off", bloom=False)
    on = render(busy_world, fxaa=mode, bloom=False)
    changed = (on != off).any(-1)
    assert changed.sum() >= 30
    pad = np.pad(off, ((radius, radius), (radius, radius), (0, 0)), mode="edge")
    k = 2 * radius + 1
    stack = np.stack([pad[dy:dy + H, dx:dx + W] for dy in range(k) for dx in range(k)])
    lo, hi = stack.min(0), stack.max(0)
    assert ((on >= lo - 2) & (on <= hi + 2)).all()
    if mode == "quality":
        luma = stack[..., 1]   # (FXAA's luma is mostly green)
        assert (luma.max(0) - luma.min(0))[changed].min() >= 3


FIGURES = ("fig1_frame", "fig4_asteroid_normal_map", "fig6_depth_map", "fig7_engine_bloom", "fig8_laser_bloom",
           "fig8b_vertex_displacement", "fig9_hologram")


def test_figures_golden(golden):
    from game.figures import render_figures
    figures = render_figures(W, H)
    assert sorted(figures) == sorted(FIGURES), "a figure went missing or appeared"
    for name, img in figures.items():
        golden.check(f"{name}_{W}x{H}", img)


GAME_SCRIPT = r'''
import hashlib
from game.figures import _world_at
from game.render import GameRenderer
w = _world_at(150)
for tile in {tiles}:
    print(tile, hashlib.sha256(GameRenderer(128, 72, tile_size=tile).render(w).tobytes()).hexdigest())
'''


def test_game_frame_is_identical_for_threads_and_tiles():
    hashes = set()
    for threads in ("1", "2"):
        out = run_python(GAME_SCRIPT.format(tiles=(16, 64)), env={"NUMBA_NUM_THREADS": threads})
        hashes |= {line.split()[1] for line in out.strip().splitlines()}
    assert len(hashes) == 1


def test_blinn_phong_sphere_matches_a_per_pixel_reference():
    """The surface program on a finely tessellated sphere, orthographic view, against numpy."""
    from game.render.programs import surface
    n = 96
    fb = Framebuffer.create(n, n, colors=2)
    fb.clear(color=(0, 0, 0, 0))
    proj = tf.orthographic(-1.2, 1.2, -1.2, 1.2, 0.1, 10.0)
    view = tf.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    model = tf.identity()
    light = np.array([0.5, 0.7, 0.6]) / np.linalg.norm([0.5, 0.7, 0.6])
    ka, kd, ks, shine = 0.3, 0.7, 0.5, 24.0
    la, ld, ls = np.array([0.2, 0.2, 0.2]), np.array([0.8, 0.8, 0.76]), np.array([1.0, 1.0, 1.0])
    u = {"mvp": proj @ view @ model, "model": model, "normal_matrix": tf.normal_matrix(model),
         "light_mvp": np.eye(4), "light_dir": light, "eye": (0.0, 0.0, 5.0), "light_ambient": la,
         "light_diffuse": ld, "light_specular": ls, "ka": ka, "kd": kd, "ks": ks, "shininess": shine,
         "receive_shadow": 0.0, "debug_view": 0.0, "has_specular_map": 0.0, "has_emissive_map": 0.0}
    one = Texture(np.ones((1, 1, 3), np.float32), filter="nearest")
    flat = Texture(np.array([[[0.5, 0.5, 1.0]]], np.float32), filter="nearest")
    Pipeline().draw(fb, surface.PROGRAM, Mesh.from_meshdata(shapes.uv_sphere(192, 96)), u,
                    {"albedo": one, "normal": flat, "specular": one, "emissive": one, "shadow": one},
                    DrawState())
    img = fb.colors[0].data[:, :, :3]
    ys, xs = np.mgrid[0:n, 0:n]
    px = ((xs + 0.5) / n * 2 - 1) * 1.2
    py = ((ys + 0.5) / n * 2 - 1) * 1.2
    r2 = px ** 2 + py ** 2
    inside = r2 < 0.95 ** 2  # away from the silhouette
    nrm = np.stack([px, py, np.sqrt(np.clip(1 - r2, 0, 1))], -1)
    pos = nrm
    v = np.array([0.0, 0.0, 5.0]) - pos
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    ndl = nrm @ light
    h = light + v
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    spec = np.where(ndl > 0, np.clip((nrm * h).sum(-1), 0, None) ** shine, 0.0)
    ref = la * ka + (ld * kd * np.clip(ndl, 0, None)[..., None]) + ls * ks * spec[..., None]
    err = np.abs(img - ref)[inside]
    assert err.max() < 0.03, err.max()
    assert np.median(err) < 2e-3


def test_pcf_factor_steps_across_a_shadow_edge():
    from game.render.programs.lighting import shadow_pcf
    size = 16
    depth = np.ones((size, size), np.float32)
    depth[:, :8] = 0.25  # an occluder over the left half (columns 0..7)
    tex = Texture(depth, filter="nearest", wrap="clamp_to_border", border=(1.0, 0, 0, 1))
    n = (np.float32(0.0), np.float32(0.0), np.float32(1.0))
    l = n  # facing the light: the minimum bias 0.005
    f32 = np.float32
    z_clip = f32(0.2)  # window depth 0.6: behind the occluder, in front of the far side
    got = []
    for col in range(5, 11):
        x = f32(((col + 0.5) / size) * 2 - 1)
        got.append(float(shadow_pcf(tex.texels, tex.info, x, f32(0.0), z_clip, n, l)))
    np.testing.assert_allclose(got, [1, 1, 2 / 3, 1 / 3, 0, 0], atol=1e-6)
    # Beyond the light's far plane and outside the map: lit.
    assert shadow_pcf(tex.texels, tex.info, f32(-0.9), f32(0.0), f32(1.5), n, l) == 0
    assert shadow_pcf(tex.texels, tex.info, f32(-3.0), f32(0.0), z_clip, n, l) == 0


@pytest.mark.parametrize("wrap,border", [("clamp_to_border", 0.1), ("clamp_to_border", 1.0),
                                         ("clamp_to_edge", 0.1), ("repeat", 0.1)])
def test_pcf_matches_nine_texel_fetches_inside_at_the_edges_and_far_outside(wrap, border):
    from game.render.programs.lighting import shadow_pcf
    from softgfx.pcf import NINTH
    from softgfx.texture import texel_fetch
    size = 8
    depth = np.random.default_rng(4).random((size, size)).astype(np.float32)
    tex = Texture(depth, filter="nearest", wrap=wrap, border=(border, 0, 0, 1))
    f32 = np.float32
    n = (f32(0.0), f32(0.0), f32(1.0))
    for x in np.linspace(-40.0, 40.0, 161):
        for y in (-33.0, -1.1, -0.97, 0.0, 0.99, 1.2, 27.0):
            for z_clip in (f32(-0.5), f32(0.3)):
                lx, ly = f32(x / size), f32(y / size)
                ref = z_clip * f32(0.5) + f32(0.5) - f32(0.005)
                ix = int(np.floor((lx * f32(0.5) + f32(0.5)) * f32(size)))
                iy = int(np.floor((ly * f32(0.5) + f32(0.5)) * f32(size)))
                occluded = f32(0.0)
                for dy in (-1, 0, 1):
                    for dx in (-1, 0, 1):
                        if ref > texel_fetch(tex.texels, tex.info, 0, ix + dx, iy + dy)[0]:
                            occluded += f32(1.0)
                got = shadow_pcf(tex.texels, tex.info, lx, ly, z_clip, n, n)
                assert got == occluded * NINTH, (x, y, z_clip)


def test_custom_obj_models_replace_the_procedural_ones(busy_world, tmp_path):
    from pathlib import Path
    from game.render import GameRenderer
    cube = Path(__file__).parent / "data" / "obj" / "cube.obj"
    base = GameRenderer(W, H).render(busy_world).copy()
    for kind in ("ship_obj", "asteroid_obj", "hologram_obj"):
        r = GameRenderer(W, H, models={kind: cube})
        img = r.render(busy_world)
        assert digest(img) != digest(base), kind
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 x\n")
    with pytest.raises(ValueError, match=r"bad\.obj:3"):
        GameRenderer(W, H, models={"ship_obj": bad})


def test_depth_views_know_which_blocks_still_hold_the_clear_value():
    from game.render.programs.lighting import shadow_pcf
    from raster_helpers import passthrough_mesh, window_to_clip
    from softgfx.programs.basic import PASSTHROUGH
    from softgfx.blocks import BLOCK
    from softgfx.pcf import NINTH
    from softgfx.targets import DepthTarget
    from softgfx.texture import INFO_CLEAN_MASK, INFO_CLEAN_VALUE, texel_fetch
    size = 64
    depth = DepthTarget(size, size)
    fb = Framebuffer([], depth)
    tex = Texture.from_depth(depth)
    mask = tex.info[int(tex.info[INFO_CLEAN_MASK]):].reshape(size // BLOCK, size // BLOCK)
    assert mask.all()                       # a new view knows nothing
    fb.clear_depth(0.75)
    assert not mask.any() and tex.info[INFO_CLEAN_VALUE] == np.float32(0.75)
    clip = window_to_clip(np.array([[20.0, 20.0], [30.0, 21.0], [25.0, 29.0]]), size, size, z=-0.5)
    pipe = Pipeline(tile_size=16)
    pipe.draw(fb, PASSTHROUGH, passthrough_mesh(clip, [0, 1, 2]),
              state=DrawState(depth_test="less", cull="none", color_write=(False,) * 4))
    pipe.finish(fb)
    drawn = np.zeros_like(mask, bool)
    drawn[20 // BLOCK:29 // BLOCK + 1, 20 // BLOCK:30 // BLOCK + 1] = True
    assert np.array_equal(mask.astype(bool), drawn)   # the triangle's pixel box, in blocks
    f32 = np.float32
    n = (f32(0.0), f32(0.0), f32(1.0))
    for z_clip in (f32(-0.9), f32(0.2), f32(0.6)):    # in front of, between and behind the depths
        for y in range(0, size, 3):
            for x in range(0, size, 3):
                lx, ly = f32((x + 0.5) / size * 2 - 1), f32((y + 0.5) / size * 2 - 1)
                ref = z_clip * f32(0.5) + f32(0.5) - f32(0.005)
                occluded = f32(0.0)
                for dy in (-1, 0, 1):
                    for dx in (-1, 0, 1):
                        if ref > texel_fetch(tex.texels, tex.info, 0, x + dx, y + dy)[0]:
                            occluded += f32(1.0)
                assert shadow_pcf(tex.texels, tex.info, lx, ly, z_clip, n, n) == occluded * NINTH, (x, y)
    depth.data                              # someone may write the array: nothing is known clean
    assert mask.all()
