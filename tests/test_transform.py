"""softgfx.transform: matrix products, lengths and the normal matrix without BLAS or LAPACK.

numpy's `@`, `dot` and `linalg` go through OpenBLAS, whose kernels are chosen for the CPU at run
time: the same product can differ in its last bit between two CPUs, and with it where a vertex
snaps. The renderer's matrices are therefore computed by softgfx.transform in a fixed order; the
last test keeps BLAS out of every module the frames depend on.
"""
from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from softgfx import transform as tf

ROOT = Path(__file__).resolve().parent.parent


def reference_product(a, b):
    """Each entry: its four float64 products summed in order k = 0..3, rounded once."""
    out = np.empty((4, 4), np.float32)
    for i in range(4):
        for j in range(4):
            acc = 0.0
            for k in range(4):
                acc = acc + float(a[i, k]) * float(b[k, j])
            out[i, j] = np.float32(acc)
    return out


def test_compose_is_the_fixed_order_product():
    rng = np.random.default_rng(4)
    for _ in range(100):
        a, b, c = (rng.standard_normal((4, 4)).astype(np.float32) for _ in range(3))
        assert np.array_equal(tf.compose(a, b), reference_product(a, b))
        assert np.array_equal(tf.compose(a, b, c), reference_product(reference_product(a, b), c))
    m = tf.compose(a)
    assert m.dtype == np.float32 and np.array_equal(m, a) and m is not a
    assert np.array_equal(tf.compose(), np.eye(4, dtype=np.float32))


def test_compose_agrees_with_the_maths():
    model = tf.compose(tf.translate(1.0, 2.0, 3.0), tf.rotate_z(math.pi / 2), tf.scale(2.0))
    p = tf.transform_point(model, (1.0, 0.0, 0.0))
    assert p == pytest.approx((1.0, 4.0, 3.0, 1.0), abs=1e-6)
    rng = np.random.default_rng(5)
    a, b = (rng.standard_normal((4, 4)) for _ in range(2))
    assert np.allclose(tf.compose(a, b), (a.astype(np.float32).astype(np.float64)
                                          @ b.astype(np.float32).astype(np.float64)), atol=1e-5)


def test_compose_refuses_other_shapes():
    with pytest.raises(ValueError, match="4x4"):
        tf.compose(np.eye(4), np.eye(3))


def test_lengths_and_normalize():
    assert tf.length((3.0, 4.0)) == 5.0 and tf.length(np.array([0.0, 0.0, 2.0])) == 2.0
    v = tf.normalize((0.0, 3.0, 4.0))
    assert v.dtype == np.float64 and np.array_equal(v, [0.0, 0.6, 0.8])
    for bad in ((0.0, 0.0, 0.0), (math.inf, 0.0, 0.0), (math.nan, 1.0, 0.0)):
        with pytest.raises(ValueError):
            tf.normalize(bad)


def test_normal_matrix_is_the_inverse_transpose():
    model = tf.compose(tf.rotate(0.7, (0.2, 1.0, 0.4)), tf.scale(1.5, 0.5, 2.0))
    n = tf.normal_matrix(model)
    expected = np.linalg.inv(model[:3, :3].astype(np.float64)).T   # only here, as a cross-check
    assert n.dtype == np.float32 and n.shape == (3, 3)
    assert np.allclose(n, expected, rtol=1e-6, atol=1e-6)
    assert np.array_equal(tf.normal_matrix(np.eye(4)), np.eye(3, dtype=np.float32))
    with pytest.raises(ValueError, match="singular"):
        tf.normal_matrix(tf.scale(1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="singular"):
        tf.normal_matrix(np.full((4, 4), np.nan))


def _normal_matrix_in_python(model):
    """The cofactors over the determinant in Python floats (IEEE doubles), rounded to float32 once."""
    (a, b, c), (d, e, f), (g, h, i) = np.asarray(model, np.float64)[:3, :3].tolist()
    cof = ((e * i - f * h, f * g - d * i, d * h - e * g),
           (c * h - b * i, a * i - c * g, b * g - a * h),
           (b * f - c * e, c * d - a * f, a * e - b * d))
    det = a * cof[0][0] + b * cof[0][1] + c * cof[0][2]
    return np.array([[v / det for v in row] for row in cof], np.float32)


def test_normal_matrix_kernel_matches_python_doubles():
    """The kernel gives the bits of the same float64 expressions in Python, for float32 and float64
    models, 3x3 and 4x4, contiguous or not, at scales from 1e-3 to 1e4."""
    rng = np.random.default_rng(11)
    for k in range(500):
        size = 4 if k % 3 else 3
        m = rng.normal(0.0, 1.0, (size, size)) * 10.0 ** rng.uniform(-3, 4)
        if k % 2:
            m = m.astype(np.float32)
        if k % 5 == 0:
            m = np.asfortranarray(m)
        got = tf.normal_matrix(m)
        assert got.dtype == np.float32 and got.shape == (3, 3)
        assert np.array_equal(got.view(np.uint32), _normal_matrix_in_python(m).view(np.uint32)), k
    with pytest.raises(ValueError, match="3x3 or 4x4"):
        tf.normal_matrix(np.eye(2))


def test_rotations_about_the_axes_are_exact_about_their_axis():
    r = tf.rotate_x(0.9)
    assert r[0, 0] == 1.0 and r[0, 1] == r[0, 2] == r[1, 0] == r[2, 0] == 0.0
    assert np.array_equal(tf.rotate(0.9, (2.0, 0.0, 0.0)), r)
    with pytest.raises(ValueError):
        tf.rotate(0.1, (0.0, 0.0, 0.0))


BLAS_CALLS = {"dot", "vdot", "inner", "matmul", "tensordot", "einsum", "einsum_path", "kron"}


def _blas_uses(path: Path, root: Path = ROOT) -> list[str]:
    """Lines of `path` that reach BLAS or LAPACK through numpy: the @ operator, np.dot and its
    kin, and np.linalg (only np.linalg.norm with an axis, a plain reduction, is allowed)."""
    tree = ast.parse(path.read_text(), str(path))
    found = []
    for node in ast.walk(tree):
        where = f"{path.relative_to(root)}:{getattr(node, 'lineno', '?')}"
        if isinstance(node, (ast.BinOp, ast.AugAssign)) and isinstance(node.op, ast.MatMult):
            found.append(f"{where} @")
        elif isinstance(node, ast.Attribute) and node.attr in BLAS_CALLS:
            found.append(f"{where} .{node.attr}")
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and isinstance(node.func.value, ast.Attribute) and node.func.value.attr == "linalg":
            if node.func.attr != "norm" or not any(k.arg == "axis" for k in node.keywords):
                found.append(f"{where} linalg.{node.func.attr}")
    return sorted(found, key=lambda u: int(u.split(":")[1].split()[0]))


def test_nothing_a_frame_depends_on_goes_through_blas():
    files = sorted(p for d in ("softgfx", "game") for p in (ROOT / d).rglob("*.py"))
    assert len(files) > 40
    uses = [u for p in files for u in _blas_uses(p)]
    assert uses == [], "BLAS/LAPACK reached from the renderer or the game:\n" + "\n".join(uses)


def test_the_blas_check_finds_what_it_looks_for(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("import numpy as np\na = np.eye(4) @ np.eye(4)\nb = np.dot(a, a)\n"
                     "c = np.linalg.inv(a)\nd = np.linalg.norm(a)\ne = np.linalg.norm(a, axis=1)\n"
                     "a @= a\nf = a.dot(a)\n")
    uses = _blas_uses(probe, tmp_path)
    assert [u.split(":")[1] for u in uses] == ["2 @", "3 .dot", "4 linalg.inv", "5 linalg.norm", "7 @",
                                               "8 .dot"]


def test_elementary_matrices_round_their_float64_entries_once():
    """translate, scale and the rotations build each entry in float64 and round it once to float32;
    rotate_x/y/z are rotate about the unit axes, bit for bit."""
    rng = np.random.default_rng(5)
    for _ in range(2000):
        x, y, z = (float(v) for v in rng.normal(size=3) * 10.0)
        want = np.eye(4)
        want[:3, 3] = (x, y, z)
        assert tf.translate(x, y, z).tobytes() == want.astype(np.float32).tobytes()
        single = np.float32([x, y, z])                   # float32 arguments are taken exactly
        assert tf.translate(*single).tobytes() == tf.translate(*single.tolist()).tobytes()
        assert tf.scale(x, y, z).tobytes() == np.diag([x, y, z, 1.0]).astype(np.float32).tobytes()
        assert tf.scale(x).tobytes() == np.diag([x, x, x, 1.0]).astype(np.float32).tobytes()
        angle = float(rng.uniform(-10.0, 10.0))
        for axis, rot in (((1, 0, 0), tf.rotate_x), ((0, 1, 0), tf.rotate_y), ((0, 0, 1), tf.rotate_z)):
            assert rot(angle).tobytes() == tf.rotate(angle, axis).tobytes()
        axis = rng.normal(size=3)
        n = math.sqrt(sum(float(c) * float(c) for c in axis))
        ux, uy, uz = (float(c) / n for c in axis)
        c, s = math.cos(angle), math.sin(angle)
        t = 1.0 - c
        want = np.eye(4)
        want[:3, :3] = [[t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy],
                        [t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux],
                        [t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c]]
        assert tf.rotate(angle, axis).tobytes() == want.astype(np.float32).tobytes()


def test_chains_and_builders_keep_their_bits():
    """compose multiplies chains of 3 or more in one kernel call and the builders fill a copy of
    the identity: the same bits as one product at a time and as np.array(nested lists, float32)."""
    rng = np.random.default_rng(5)
    for n in range(1, 7):
        for _ in range(20):
            ms = [rng.normal(0.0, 3.0, (4, 4)) for _ in range(n)]
            ms[0] = ms[0].astype(np.float32)   # float32 and float64 inputs mixed
            expected = np.ascontiguousarray(ms[0], np.float32)
            for m in ms[1:]:
                expected = reference_product(expected, np.ascontiguousarray(m, np.float32))
            got = tf.compose(*ms)
            assert got.dtype == np.float32 and got.shape == (4, 4) and got.flags.c_contiguous
            assert got.tobytes() == expected.tobytes()
    a = tf.translate(1.0, 2.0, 3.0)
    assert tf.compose(a) is not a and tf.compose(a).tobytes() == a.tobytes()
    with pytest.raises(ValueError, match="4x4"):
        tf.compose(a, a, np.eye(3))
    for x, y, z in rng.normal(0.0, 100.0, (30, 3)).tolist() + [(1e-40, -0.0, 3e38)]:
        assert tf.translate(x, y, z).tobytes() == np.array(
            [[1.0, 0.0, 0.0, x], [0.0, 1.0, 0.0, y], [0.0, 0.0, 1.0, z], [0.0, 0.0, 0.0, 1.0]], np.float32).tobytes()
        assert tf.scale(x, y, z).tobytes() == np.array(
            [[x, 0.0, 0.0, 0.0], [0.0, y, 0.0, 0.0], [0.0, 0.0, z, 0.0], [0.0, 0.0, 0.0, 1.0]], np.float32).tobytes()
        angle = x / 7.0
        c, s = math.cos(angle), math.sin(angle)
        t = 1.0 - c
        for (ux, uy, uz), got in (((1.0, 0.0, 0.0), tf.rotate_x(angle)), ((0.0, 1.0, 0.0), tf.rotate_y(angle)),
                                  ((0.0, 0.0, 1.0), tf.rotate_z(angle))):
            expected = np.array([[t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy, 0.0],
                                 [t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux, 0.0],
                                 [t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c, 0.0],
                                 [0.0, 0.0, 0.0, 1.0]], np.float32)
            assert got.tobytes() == expected.tobytes()
    assert tf.scale(2).tobytes() == np.diag(np.float32([2, 2, 2, 1])).tobytes()


def test_trs_is_the_composed_chain_bit_for_bit():
    """tf.trs builds translate · rotations · scale in one kernel call: the same bits as composing
    the factors (cos and sin in the kernel are the same library functions as Python's math), for
    any number of rotations up to three, float32 or float64 positions, large and tiny angles."""
    rng = np.random.default_rng(11)
    axes_of = {"x": tf.rotate_x, "y": tf.rotate_y, "z": tf.rotate_z}
    for i in range(600):
        k = i % 4
        axes = "".join(rng.choice(list("xyz"), k))
        angles = rng.normal(0.0, 4.0, k) if i % 2 else rng.uniform(-3e4, 3e4, k)
        position = rng.normal(0.0, 60.0, 3).astype(np.float32 if i % 3 else np.float64)
        scale_xyz = rng.uniform(0.001, 20.0, 3)
        expected = tf.compose(tf.translate(*position), *[axes_of[a](float(v)) for a, v in zip(axes, angles)],
                              tf.scale(*scale_xyz))
        got = tf.trs(position, list(zip(axes, angles)), scale_xyz)
        assert got.dtype == np.float32 and got.shape == (4, 4)
        assert got.tobytes() == expected.tobytes(), (axes, angles, position, scale_xyz)
    assert tf.trs((1.0, 2.0, 3.0)).tobytes() == tf.translate(1.0, 2.0, 3.0).tobytes()
    with pytest.raises(ValueError, match="at most three"):
        tf.trs((0, 0, 0), [("x", 1.0)] * 4)
    with pytest.raises(ValueError, match="axis"):
        tf.trs((0, 0, 0), [("w", 1.0)])
