"""The rules every numba function in softgfx/ and game/ follows, and what they buy.

- no fastmath (it lets LLVM fuse and reorder: the bits would depend on the compiler's choices);
- the "numpy" error model: a float division by zero gives inf/NaN instead of raising. Code in a
  `prange` loop always runs under it, and numba compiles a helper under the model of its first
  caller, so one model everywhere keeps a one-thread path and a parallel path of the same work
  alike on degenerate input;
- no numba `inline="always"`: helpers are `softgfx.jit.inlined` (LLVM copies them into their
  callers; numba's own inlining typed every copy again and multiplied the callers' compile time),
  `refcount_free` or `allocating`, which set the flags a helper would otherwise inherit from
  whichever caller compiled it first;
- no numpy call in a parallel kernel that numba turns into a parallel loop of its own (np.zeros,
  np.ones, np.arange, reductions...): each such loop wakes every thread, which costs more than a
  small draw's work. Kernels allocate with np.empty and fill in loops (softgfx.jit.zero_fill).
"""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from softgfx import jit, setup

ROOT = Path(__file__).resolve().parent.parent


def _jit_calls():
    for path in sorted(p for d in ("softgfx", "game") for p in (ROOT / d).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) == "njit":
                yield f"{path.relative_to(ROOT)}:{node.lineno}", {k.arg: k.value for k in node.keywords}


_HELPER_DECORATORS = ("inlined", "refcount_free", "allocating")


def _decorated_helpers():
    for path in sorted(p for d in ("softgfx", "game") for p in (ROOT / d).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.FunctionDef):
                for dec in node.decorator_list:
                    if getattr(dec, "id", None) in _HELPER_DECORATORS:
                        yield f"{path.relative_to(ROOT)}:{node.lineno}", dec.id


def test_every_helper_uses_the_numpy_error_model_and_no_fastmath():
    calls = list(_jit_calls())
    assert len(calls) + len(list(_decorated_helpers())) > 100
    # softgfx/jit.py's own njit call takes the model from `kernel`'s options (tested below)
    bad = [where for where, kw in calls if not where.startswith("softgfx/jit.py")
           and not (isinstance(kw.get("error_model"), ast.Constant) and kw["error_model"].value == "numpy")]
    assert bad == [], "njit without error_model='numpy':\n" + "\n".join(bad)
    assert not [w for w, kw in calls if "fastmath" in kw]


def test_no_helper_is_inlined_by_numba_and_the_decorators_set_both_inherited_flags():
    numba_inlined = [where for where, kw in _jit_calls()
                     if isinstance(kw.get("inline"), ast.Constant) and kw["inline"].value == "always"]
    assert numba_inlined == [], "numba-level inlining (use softgfx.jit.inlined):\n" + "\n".join(numba_inlined)
    assert len(list(_decorated_helpers())) > 50

    def helper(x):
        return x + 1

    expected = {jit.inlined: (False, True), jit.refcount_free: (False, False), jit.allocating: (True, False)}
    for decorator, (nrt, forceinline) in expected.items():
        dispatcher = decorator(helper)
        options = dispatcher.targetoptions
        assert options["_nrt"] is nrt and options["forceinline"] is forceinline, decorator.__name__
        assert options["error_model"] == "numpy" and "fastmath" not in options
        assert type(dispatcher._cache).__name__ == "FunctionCache"   # (cache=True; NullCache without)
    # the generated shader modules wrap plain shader functions the same way
    import sys
    from softgfx.programs.basic import PASSTHROUGH
    generated = Path(sys.modules[PASSTHROUGH.fragment.py_func.__module__].__file__).read_text()
    assert "= inlined(_fragment)" in generated and "inline=" not in generated


# numpy functions numba's parallel transform runs as parallel loops (its documentation lists the
# allocations zeros/ones/arange/linspace, the reductions and dot); elementwise array expressions
# are too, but an AST cannot tell them from arithmetic on scalars.
_PARALLELISED_CALLS = {"zeros", "ones", "full", "zeros_like", "ones_like", "full_like", "arange", "linspace",
                       "sum", "prod", "min", "max", "mean", "argmin", "argmax", "dot", "cumsum"}


def _is_parallel_kernel(fn: ast.FunctionDef) -> bool:
    for dec in fn.decorator_list:
        if (isinstance(dec, ast.Call) and getattr(dec.func, "id", getattr(dec.func, "attr", None)) == "kernel"
                and any(k.arg == "parallel" and isinstance(k.value, ast.Constant) and k.value.value
                        for k in dec.keywords)):
            return True
    return False


def _parallelised_calls(source: str, name: str):
    for fn in ast.walk(ast.parse(source, name)):
        if isinstance(fn, ast.FunctionDef) and _is_parallel_kernel(fn):
            for node in ast.walk(fn):
                f = node.func if isinstance(node, ast.Call) else None
                if (isinstance(f, ast.Attribute) and f.attr in _PARALLELISED_CALLS
                        and isinstance(f.value, ast.Name) and f.value.id in ("np", "numpy")):
                    yield f"{name}:{node.lineno} {fn.name}: np.{f.attr}"


def test_parallel_kernels_make_no_hidden_parallel_loops():
    paths = sorted(p for d in ("softgfx", "game") for p in (ROOT / d).rglob("*.py"))
    kernels = sum(_is_parallel_kernel(fn) for p in paths for fn in ast.walk(ast.parse(p.read_text()))
                  if isinstance(fn, ast.FunctionDef))
    assert kernels > 30
    bad = [hit for p in paths for hit in _parallelised_calls(p.read_text(), str(p.relative_to(ROOT)))]
    assert bad == [], "parallel kernels making parallel loops of their own:\n" + "\n".join(bad)
    # ... and the check sees one
    planted = "@kernel(parallel=True)\ndef k(n):\n    return np.zeros(n)\n"
    assert list(_parallelised_calls(planted, "planted")) == ["planted:3 k: np.zeros"]


def test_zero_fill_zeroes():
    a = np.full(5, 7.0, np.float32)
    jit.zero_fill(a)
    assert a.tolist() == [0.0] * 5


def test_kernels_get_the_numpy_error_model():
    assert jit.registered_kernels()
    for k in jit.registered_kernels():
        assert k.dispatcher.targetoptions.get("error_model") == "numpy", k.__name__
        assert not k.dispatcher.targetoptions.get("fastmath"), k.__name__
        # the GIL is released while a kernel runs: the game's display presents beside a render
        assert k.dispatcher.targetoptions.get("nogil") is True, k.__name__
    with pytest.raises(ValueError, match="error model"):
        jit.kernel(error_model="python")
    with pytest.raises(ValueError, match="fastmath"):
        jit.kernel(fastmath=True)


@pytest.mark.parametrize("n", [1, 2049])
def test_clipping_at_w_zero_gives_a_defined_result(n):
    """A vertex with w = 1e30 and one just behind the near plane: the near-plane intersection,
    computed from the inside vertex, rounds to w = 0 (1e30 + (0.36 - 1e30)). Small and large
    draws alike give finite, in-range screen triangles, the same ones.
    (Found by the bounds-checked fuzz test; before, the one-thread path raised ZeroDivisionError.)"""
    tri = np.array([[1.3272864, -0.61234808, -1.783291, 0.35797200], [-2.8421953, 0.51621521, 2.5596368, 0.96654677],
                    [1.4886279, -1.0942902, 0.83664596, 1e30]], np.float32)
    clip = np.tile(tri, (n, 1))
    indices = np.arange(3 * n, dtype=np.int32).reshape(n, 3)
    tris, status, _ = setup.setup_triangles(clip, indices, 64, 48, setup.CULL_NONE)
    assert status.shape == (n,) and (status == setup.ST_CLIPPED).all() and tris.count >= n
    band = setup.GUARD_BAND_PIXELS * setup.SUBPIXEL
    for c in (tris.x, tris.y):
        assert ((c >= -band) & (c <= band)).all()
    assert np.isfinite(tris.z).all() and np.isfinite(tris.inv_w).all() and (tris.inv_w > 0).all()
    assert ((tris.box[:, 0] >= 0) & (tris.box[:, 2] <= 64) & (tris.box[:, 1] >= 0) & (tris.box[:, 3] <= 48)).all()
    per = tris.count // n
    if n > 1:
        for name in ("x", "y", "z", "inv_w", "area", "bias", "weights", "box"):
            a = getattr(tris, name)
            assert np.array_equal(a[:per], a[-per:]), name


def test_freezing_the_loaded_objects_takes_them_out_of_full_collections():
    import gc
    kept = [[k] for k in range(10)]              # lists: objects the collector tracks
    try:
        n = jit.freeze_loaded_objects()
        assert n == gc.get_freeze_count() >= len(kept)
        gc.collect()
        assert not any(o is kept[0] for o in gc.get_objects())   # no longer walked by any collection
        gc.unfreeze()
        assert any(o is kept[0] for o in gc.get_objects())
    finally:
        gc.unfreeze()

