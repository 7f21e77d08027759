"""Bad calls raise ValueError/TypeError saying what is wrong, before any kernel runs."""
from __future__ import annotations

import numpy as np
import pytest

from softgfx import shapes
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.programs import lit_textured
from softgfx.programs.basic import PASSTHROUGH, SOLID
from softgfx.targets import ColorTarget, DepthTarget, Framebuffer
from softgfx.texture import Texture

GOOD_ATTRS = np.zeros((3, 8), np.float32)
GOOD_IDX = np.array([[0, 1, 2]])


def test_mesh_validation():
    with pytest.raises(TypeError, match="float32"):
        Mesh(GOOD_ATTRS.astype(np.float64), GOOD_IDX)
    with pytest.raises(ValueError, match="shape"):
        Mesh(np.zeros(8, np.float32), GOOD_IDX)
    with pytest.raises(ValueError, match=r"indices must lie in \[0, 3\)"):
        Mesh(GOOD_ATTRS, np.array([[0, 1, 3]]))
    with pytest.raises(ValueError, match=r"indices must lie"):
        Mesh(GOOD_ATTRS, np.array([[0, -1, 2]]))
    with pytest.raises(TypeError, match="integers"):
        Mesh(GOOD_ATTRS, np.array([[0.0, 1.0, 2.0]]))
    with pytest.raises(ValueError, match=r"\(M, 3\)"):
        Mesh(GOOD_ATTRS, np.array([[0, 1], [1, 2]]))


def test_draw_validation():
    fb = Framebuffer.create(8, 8, colors=1)
    pipe = Pipeline()
    mesh = Mesh(GOOD_ATTRS, GOOD_IDX)
    with pytest.raises(TypeError, match="Framebuffer"):
        pipe.draw("fb", PASSTHROUGH, mesh)
    with pytest.raises(TypeError, match="Program"):
        pipe.draw(fb, "prog", mesh)
    with pytest.raises(TypeError, match="Mesh"):
        pipe.draw(fb, PASSTHROUGH, GOOD_ATTRS)
    with pytest.raises(ValueError, match="reads 8 attributes"):
        pipe.draw(fb, PASSTHROUGH, Mesh(np.zeros((3, 4), np.float32), GOOD_IDX))
    with pytest.raises(ValueError, match="unknown uniforms"):
        pipe.draw(fb, PASSTHROUGH, mesh, uniforms={"mvp": np.eye(4)})
    with pytest.raises(ValueError, match="missing uniforms"):
        pipe.draw(fb, SOLID, mesh, uniforms={"mvp": np.eye(4)})
    with pytest.raises(ValueError, match="'mvp' needs 16 floats"):
        pipe.draw(fb, SOLID, mesh, uniforms={"mvp": np.eye(3), "color": (1, 1, 1, 1)})
    with pytest.raises(TypeError, match="DrawState"):
        pipe.draw(fb, PASSTHROUGH, mesh, state="opaque")
    with pytest.raises(ValueError, match="depth target"):
        pipe.draw(Framebuffer.create(8, 8, depth=False), PASSTHROUGH, mesh)


def test_pack_uniforms_same_bits_on_every_path():
    """The packing of the usual values (floats, tuples, numeric arrays: one conversion of a list)
    gives the bits of the one-uniform-at-a-time path, and values of the wrong size or kind still
    get the error naming the uniform."""
    from softgfx.pipeline import Program
    prog = Program("p", SOLID.vertex, None, varyings=0,
                   uniforms=(("m", 16), ("v", 3), ("s", 1), ("q", 4)))
    m64 = np.arange(16, dtype=np.float64).reshape(4, 4) / 3.0
    cases = [
        {"m": m64, "v": (0.1, 2, True), "s": 1.0 / 3.0, "q": np.array([1, 2, 3, 4], np.int64)},
        {"m": m64.astype(np.float32), "v": [0.1, 0.2, 0.3], "s": np.float32(0.7), "q": (3.4e38, -1e-50, 0.5, 2)},
        {"m": m64.T, "v": np.array([1.0, 2.0, 3.0]), "s": 3, "q": (np.float32(0.1), np.float64(0.1), 7, False)},
        {"m": m64[::2].repeat(2, axis=0), "v": (1.5, 2.5, 3.5), "s": True, "q": np.ones((2, 2), np.uint8)},
    ]
    for values in cases:
        fast, each = prog.pack_uniforms(values), prog._pack_each(values)
        assert fast.dtype == np.float32 and fast.shape == (24,)
        assert fast.tobytes() == each.tobytes()
    bad = dict(cases[0])
    for key, value in (("v", (1.0, 2.0)), ("s", (1.0, 2.0)), ("m", np.eye(3))):
        with pytest.raises(ValueError, match=f"'{key}' needs"):
            prog.pack_uniforms({**bad, key: value})
    for value in (("a", "b", "c"), ((1, 2), 3, 4)):
        with pytest.raises((TypeError, ValueError)):
            prog.pack_uniforms({**bad, "v": value})


def test_texture_binding_validation():
    fb = Framebuffer.create(8, 8, colors=2)
    pipe = Pipeline()
    mesh = Mesh.from_meshdata(shapes.cube())
    u = lit_textured.uniforms(np.eye(4), np.eye(4), np.eye(4), (0, 0, 1), (0, 1, 0))
    with pytest.raises(ValueError, match="needs texture 'albedo'"):
        pipe.draw(fb, lit_textured.PROGRAM, mesh, u)
    with pytest.raises(ValueError, match="unknown texture"):
        pipe.draw(fb, lit_textured.PROGRAM, mesh, u, {"albedo": Texture(np.ones((2, 2))), "normal": None})
    with pytest.raises(TypeError, match="softgfx Texture"):
        pipe.draw(fb, lit_textured.PROGRAM, mesh, u, {"albedo": np.ones((2, 2, 3))})


def test_state_targets_and_textures_validation():
    with pytest.raises(ValueError, match="depth_test"):
        DrawState(depth_test="greater-ish")
    with pytest.raises(ValueError, match="blend"):
        DrawState(blend="multiply")
    with pytest.raises(ValueError, match="cull"):
        DrawState(cull="sideways")
    with pytest.raises(ValueError, match="size"):
        ColorTarget(0, 5)
    with pytest.raises(TypeError, match="integers"):
        DepthTarget(4.5, 5)
    with pytest.raises(ValueError, match="same size"):
        Framebuffer([ColorTarget(4, 4)], DepthTarget(5, 4))
    with pytest.raises(ValueError, match="at most"):
        Framebuffer([ColorTarget(4, 4) for _ in range(5)])
    with pytest.raises(ValueError, match="tile_size"):
        Pipeline(tile_size=0)
    for lanes in (0, 2.0, -3):
        with pytest.raises(ValueError, match="lanes"):
            Pipeline(lanes=lanes)
    with pytest.raises(ValueError, match="NaN"):
        Texture(np.full((2, 2), np.nan))
    with pytest.raises(ValueError, match="wrap mode"):
        Texture(np.ones((2, 2)), wrap="mirror-ish")
    with pytest.raises(ValueError, match="filter"):
        Texture(np.ones((2, 2)), filter="anisotropic")
    with pytest.raises(TypeError, match="uint8 or floating"):
        Texture(np.ones((2, 2), np.int32))
    with pytest.raises(ValueError, match="shape"):
        Texture(np.ones((2, 2, 5)))
