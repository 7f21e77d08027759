"""Shader programs (softgfx.shader): functions bound by name, and the batch kernels softgfx writes."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import run_python
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.shader import CachedStages, shader_program
from softgfx.shading import F1
from softgfx.targets import DepthTarget, Framebuffer
from softgfx.texture import Texture, texture

W, H = 24, 16
OVERDRAW = DrawState(depth_test="always", depth_write=False, cull="none")


def quad_vertex(uv, clip, u):          # declared order: clip, uv; bound by name
    return (clip[0] * u.scale, clip[1] * u.scale, clip[2], clip[3]), uv


def quad_fragment(u, frag_coord, image, uv):
    c = texture(image, uv[0], uv[1])
    return ((c[0] * u.tint[0], c[1] * u.tint[1], c[2] * u.tint[2], F1),
            (frag_coord[0], frag_coord[1], frag_coord[2], u.matrix[5]))


def half_fragment(frag_coord, uv, image):
    c = texture(image, uv[0], uv[1])
    return frag_coord[0] >= np.float32(W / 2), (c[0], c[1], c[2], F1)


UNIFORMS = [("matrix", 16), ("tint", 3), ("scale", 1)]
QUAD = shader_program("test quad", quad_vertex, quad_fragment, uniforms=UNIFORMS,
                      attributes=[("clip", 4), ("uv", 2)], varyings=[("uv", 2)], textures=("image",), outputs=2)
HALF = shader_program("test half", quad_vertex, half_fragment, uniforms=UNIFORMS,
                      attributes=[("clip", 4), ("uv", 2)], varyings=[("uv", 2)], textures=("image",), discards=True)


def _quad() -> Mesh:
    attrs = np.array([[-1, -1, 0, 1, 0, 0], [1, -1, 0, 1, 1, 0], [1, 1, 0, 1, 1, 1], [-1, 1, 0, 1, 0, 1]], np.float32)
    return Mesh(attrs, np.array([[0, 1, 2], [0, 2, 3]], np.int32))


def _image() -> np.ndarray:
    return np.random.default_rng(7).random((H, W, 4), dtype=np.float32)


def _uniforms(scale=1.0) -> dict:
    return {"matrix": np.arange(16, dtype=np.float32) / 4, "tint": (0.5, 0.25, 2.0), "scale": scale}


def test_a_shader_program_binds_attributes_uniforms_varyings_and_textures_by_name():
    fb = Framebuffer.create(W, H, colors=2)
    fb.clear((0.0, 0.0, 0.0, 0.0))
    image = _image()
    pipe = Pipeline(tile_size=8)
    pipe.draw(fb, QUAD, _quad(), _uniforms(), {"image": Texture(image, filter="nearest")}, OVERDRAW)
    pipe.finish(fb)
    colour, coords = fb.colors[0].data, fb.colors[1].data
    # Each pixel's centre reads its own texel (row 0 of the image and of the targets: v = 0, the bottom).
    tint = np.array([0.5, 0.25, 2.0], np.float32)
    np.testing.assert_array_equal(colour[:, :, :3], image[:, :, :3] * tint)
    np.testing.assert_array_equal(colour[:, :, 3], 1.0)
    ys, xs = np.mgrid[0:H, 0:W].astype(np.float32) + np.float32(0.5)
    np.testing.assert_array_equal(coords[:, :, 0], xs)
    np.testing.assert_array_equal(coords[:, :, 1], ys)
    np.testing.assert_array_equal(coords[:, :, 2], 0.5)
    np.testing.assert_array_equal(coords[:, :, 3], 1.25)   # matrix[5], by name


def test_a_fragment_that_discards_leaves_the_target_as_it_was():
    fb = Framebuffer.create(W, H, colors=1)
    fb.clear((0.0, 0.0, 0.0, 0.0))
    image = _image()
    Pipeline(tile_size=8).draw(fb, HALF, _quad(), _uniforms(), {"image": Texture(image, filter="nearest")}, OVERDRAW)
    out = fb.colors[0].data
    np.testing.assert_array_equal(out[:, :W // 2], 0.0)
    np.testing.assert_array_equal(out[:, W // 2:, :3], image[:, W // 2:, :3])


def test_a_uniform_is_read_by_name_in_the_vertex_stage():
    fb = Framebuffer.create(W, H, colors=1)
    fb.clear((0.0, 0.0, 0.0, 0.0))
    pipe = Pipeline(tile_size=8)
    pipe.draw(fb, QUAD, _quad(), _uniforms(scale=0.5), {"image": Texture(_image(), filter="nearest")}, OVERDRAW)
    covered = fb.colors[0].data[:, :, 3] > 0
    assert covered.sum() == (W // 2) * (H // 2)   # the quad scaled by half about the centre
    assert covered[H // 4:3 * H // 4, W // 4:3 * W // 4].all()


def _nothing(u):
    return u.scale


def test_bad_shader_programs_get_clear_errors():
    quad = dict(uniforms=UNIFORMS, attributes=[("clip", 4), ("uv", 2)], varyings=[("uv", 2)], textures=("image",))
    with pytest.raises(ValueError, match="'nope' is none of"):
        shader_program("bad", quad_vertex, _takes_nope, **quad)
    with pytest.raises(TypeError, match="module-level function"):
        shader_program("bad", lambda clip: clip, None, attributes=[("clip", 4)])
    with pytest.raises(ValueError, match="has the name of a varying"):
        shader_program("bad", quad_vertex, quad_fragment, **{**quad, "textures": ("uv",)})
    with pytest.raises(ValueError, match="not both"):
        shader_program("bad", quad_vertex, quad_fragment, **quad, stages=CachedStages(_nothing, _nothing, 1))
    with pytest.raises(ValueError, match="bad uniform"):
        shader_program("bad", quad_vertex, quad_fragment, **{**quad, "uniforms": [("u", 4)]})
    with pytest.raises(ValueError, match="must have 2 floats"):
        shader_program("bad", quad_vertex, quad_fragment, **{**quad, "varyings": [("uv", 3)]})
    for uniforms in ([("class", 1)], [("_hidden", 1)], [("flag", True)], [("half", 2.5)], "mvp"):
        with pytest.raises((ValueError, TypeError)):
            shader_program("bad", quad_vertex, quad_fragment, **{**quad, "uniforms": uniforms})
    with pytest.raises(TypeError, match="not the string"):
        shader_program("bad", quad_vertex, quad_fragment, **{**quad, "textures": "image"})
    with pytest.raises(ValueError, match="given once"):
        shader_program("bad", quad_vertex, quad_fragment, **{**quad, "textures": ("image", "image")})
    with pytest.raises(ValueError, match="no varying 'st'"):
        shader_program("bad", quad_vertex, quad_fragment, **quad, uv="st")
    with pytest.raises(ValueError, match="outputs"):
        shader_program("bad", quad_vertex, quad_fragment, **quad, outputs=0)
    with pytest.raises(ValueError, match="width"):
        shader_program("bad", quad_vertex, None, **quad, stages=CachedStages(_nothing, _nothing, 0))


def _takes_nope(nope):
    return nope


def big_fragment(u):
    return (u.big[17], u.big[0], F1, F1)


def staged_prepare(uv):
    return (uv[0] + uv[1],)


def staged_resolve(p):
    return (p[0], p[0], p[0], F1)


BIG = shader_program("test big uniform", quad_vertex, big_fragment, uniforms=UNIFORMS + [("big", 20)],
                     attributes=[("clip", 4), ("uv", 2)], varyings=[("uv", 2)])
STAGED = shader_program("test staged", quad_vertex, uniforms=UNIFORMS, attributes=[("clip", 4), ("uv", 2)],
                        varyings=[("uv", 2)], stages=CachedStages(staged_prepare, staged_resolve, 1))


def test_a_large_uniform_is_an_array_and_one_prepared_float_is_a_one_tuple():
    fb = Framebuffer.create(W, H, colors=1)
    big = np.arange(20, dtype=np.float32) / 32
    Pipeline(tile_size=8).draw(fb, BIG, _quad(), {**_uniforms(), "big": big}, state=OVERDRAW)
    np.testing.assert_array_equal(fb.colors[0].data[:, :, :2], np.broadcast_to([big[17], big[0]], (H, W, 2)))
    fb = Framebuffer.create(W, H, colors=1)
    pipe = Pipeline(tile_size=8)
    pipe.draw(fb, STAGED, _quad(), _uniforms())
    pipe.finish(fb)
    ys, xs = np.mgrid[0:H, 0:W].astype(np.float32) + np.float32(0.5)
    expected = xs / np.float32(W) + ys / np.float32(H)
    np.testing.assert_allclose(fb.colors[0].data[:, :, 0], expected, atol=1e-5)


def test_a_colour_program_drawn_into_a_depth_only_framebuffer_writes_depth():
    fb = Framebuffer([], DepthTarget(W, H))
    state = DrawState(depth_test="always", depth_write=True, blend="alpha", cull="none")
    Pipeline(tile_size=8).draw(fb, QUAD, _quad(), _uniforms(), {"image": Texture(_image())}, state)
    np.testing.assert_array_equal(fb.depth.data, 0.5)


SHADER_MODULE = '''
from softgfx.shader import shader_program
from softgfx.shading import F1

def vertex(clip):
    return clip

def fragment():
    return (F1, F1, F1, {alpha})

PROGRAM = shader_program("user flat", vertex, fragment, attributes=[("clip", 4)])
'''

SHOW = '''
import os, numpy as np
import user_shader
from softgfx.precompile import qualified_name
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.targets import DepthTarget, Framebuffer
k = user_shader.PROGRAM.fragment
path = k.py_func.__code__.co_filename
cached = k.is_cached()
fb = Framebuffer.create(4, 4, colors=1)
mesh = Mesh(np.array([[-1, -1, 0, 1], [3, -1, 0, 1], [-1, 3, 0, 1]], np.float32), np.array([[0, 1, 2]], np.int32))
Pipeline().draw(fb, user_shader.PROGRAM, mesh, state=DrawState(depth_test="always", cull="none"))
print(qualified_name(k), os.stat(path).st_mtime_ns, cached, float(fb.colors[0].data[0, 0, 3]))
'''


def test_generated_modules_are_written_once_and_follow_the_shader_source(tmp_path):
    """A second process finds the generated module as the first wrote it (same file, same time
    stamp) and its kernels in numba's cache; an edited shader gets a module of its own."""
    (tmp_path / "user_shader.py").write_text(SHADER_MODULE.format(alpha="F1"))
    env = {"PYTHONPATH": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
           "XDG_CACHE_HOME": str(tmp_path / "cache")}
    first = run_python(SHOW, env=env).split()
    second = run_python(SHOW, env=env).split()
    assert first[0] == second[0] and first[0].startswith("softgfx.generated.user_flat_")
    assert first[1] == second[1]                      # not rewritten
    assert (first[2], second[2]) == ("False", "True")  # compiled once, then loaded
    assert first[3] == second[3] == "1.0"
    (tmp_path / "user_shader.py").write_text(SHADER_MODULE.format(alpha="F1 * 0.5"))
    edited = run_python(SHOW, env=env).split()
    assert edited[0] != first[0] and edited[2] == "False" and edited[3] == "0.5"


def test_the_loops_around_shaders_and_the_samplers_they_call_count_no_references():
    """softgfx.jit.refcount_free: the per-row loops a program's kernels hand their runs to, and the
    helpers shaders call once a fragment with arrays, are compiled without numba's reference
    counting; a shader that allocates an array is refused when its kernel compiles."""
    import sys

    from numba.core.errors import TypingError

    from softgfx.pcf import pcf3x3, pcf3x3_blocks
    from softgfx.post.fxaa import fxaa_quality_plan
    from softgfx.texture import sample, texel_fetch

    generated = sys.modules[QUAD.fragment.py_func.__module__]
    staged = sys.modules[STAGED.fragment.py_func.__module__]
    for helper in (generated._fragment_rows, generated._vertex_rows, staged._fragment_rows, staged._prepare_rows,
                   staged._resolve_rows, sample, texel_fetch, pcf3x3, pcf3x3_blocks, fxaa_quality_plan):
        assert helper.targetoptions.get("_nrt") is False, helper
    fb = Framebuffer.create(W, H, colors=1)
    with pytest.raises(TypingError, match="Only accept returning of array passed into the function"):
        Pipeline(tile_size=8).draw(fb, ALLOCATES, _quad(), _uniforms(), state=OVERDRAW)


def allocating_fragment(uv):
    scratch = np.zeros(2, np.float32)
    scratch[0] = uv[0]
    return (scratch[0], F1, F1, F1)


ALLOCATES = shader_program("test allocates", quad_vertex, allocating_fragment, uniforms=UNIFORMS,
                           attributes=[("clip", 4), ("uv", 2)], varyings=[("uv", 2)])


def _poisoned_outputs(monkeypatch):
    """Make every fragment kernel's output arrays start as NaN instead of whatever memory held."""
    original = Pipeline._outputs

    def poisoned(self, fb, p, n):
        outs = original(self, fb, p, n)
        for out in outs:
            out.fill(np.nan)
        return outs

    monkeypatch.setattr(Pipeline, "_outputs", poisoned)


def _quad_pictures() -> list[np.ndarray]:
    fb = Framebuffer.create(W, H, colors=2)
    fb.clear((0.0, 0.0, 0.0, 0.0))
    tex = {"image": Texture(_image(), filter="nearest")}
    Pipeline(tile_size=8).draw(fb, QUAD, _quad(), _uniforms(), tex, OVERDRAW)
    Pipeline(tile_size=8).draw(fb, HALF, _quad(), _uniforms(scale=0.5), tex, DrawState(
        depth_test="always", depth_write=False, cull="none", blend="alpha"))
    return [fb.colors[0].data.copy(), fb.colors[1].data.copy()]


def test_fragment_kernels_write_every_output_value_they_keep(monkeypatch):
    """The pipeline hands fragment kernels uncleared output arrays (softgfx.pipeline's module
    docstring): every kept value must be written by the kernel. With the arrays filled with NaN
    first, the programs here (two outputs, a discarding one), softgfx's lit textured and lit
    mapped programs (the demo and orbit scenes) and the game's draw the same bytes."""
    from softgfx.demo import render_demo
    from softgfx.orbit import OrbitScene
    from game.render.frame import GameRenderer
    from game.flight import fly

    def pictures():
        out = _quad_pictures() + [render_demo(64, 36), OrbitScene(64, 36, Pipeline(tile_size=32)).frame(3).colors[0].to_rgb8()]
        for cache in (False, True):
            renderer = GameRenderer(64, 36, seed=7, cache_static=cache)
            out += [renderer.render(world).copy() for i, world in enumerate(fly(7, 40)) if i % 10 == 9]
        return out

    expected = pictures()
    _poisoned_outputs(monkeypatch)
    actual = pictures()
    assert len(actual) == len(expected)
    for k, (a, e) in enumerate(zip(actual, expected)):
        np.testing.assert_array_equal(a, e, err_msg=f"picture {k}")
