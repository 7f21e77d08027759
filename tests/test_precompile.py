"""The compile helper (softgfx.precompile) and the game's kernel list (game.kernel_signatures)."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from numba.core import types

from softgfx import precompile
from softgfx.precompile import SignatureError, decode_type, encode_type

from conftest import ROOT, run_python


def test_argument_types_round_trip():
    f32 = types.float32
    samples = [
        types.int64, types.uint8, types.float32, types.float64, types.boolean, types.none,
        types.Array(f32, 2, "C"), types.Array(f32, 2, "C", readonly=True), types.Array(types.int32, 3, "F"),
        types.Array(types.uint8, 1, "A", aligned=False), types.Array(types.boolean, 1, "C"),
        types.Tuple(()), types.UniTuple(types.Array(f32, 1, "C"), 3),
        types.Tuple([types.Array(f32, 2, "C"), types.int64, types.Tuple(())]),
    ]
    for t in samples:
        data = encode_type(t)
        assert json.loads(json.dumps(data)) == data
        assert decode_type(data) == t, t


def test_unlistable_types_and_bad_data_are_errors():
    with pytest.raises(SignatureError):
        encode_type(types.unicode_type)
    with pytest.raises(SignatureError):
        encode_type(types.Array(types.complex64, 1, "C"))
    for bad in ("float96", "Array", ["array", "float32", 2, "Z", False, True], ["array", "float32", -1, "C", False, True],
                ["array", "float32", True, "C", False, True], ["tuple", "x"], ["tuple"], 3, None, {"a": 1}):
        with pytest.raises(SignatureError):
            decode_type(bad)


def test_list_files(tmp_path):
    entries = [["softgfx.clear.mark_blocks", ["int64", ["array", "uint8", 2, "C", False, True]]]]
    path = tmp_path / "list.json"
    precompile.save(path, entries)
    assert precompile.load(path) == entries
    for text in ("", "[]", '{"format": 2, "kernels": []}', '{"format": 1, "kernels": [["x"]]}',
                 '{"format": 1, "kernels": [[1, []]]}', "{nope"):
        path.write_text(text)
        with pytest.raises(SignatureError):
            precompile.load(path)
    with pytest.raises(SignatureError, match="cannot read"):
        precompile.load(tmp_path / "missing.json")


def test_out_of_date_entries_resolve_to_nothing():
    assert precompile.resolve(["softgfx.no_such_module.kernel", []]) is None
    assert precompile.resolve(["softgfx.clear.no_such_kernel", []]) is None
    assert precompile.resolve(["os.getcwd", []]) is None                   # not a kernel
    assert precompile.resolve(["softgfx.jit.zero_fill", ["int64"]]) is None   # a helper, not an entry kernel
    assert precompile.resolve(["softgfx.clear.mark_blocks", [["array", "float96", 2, "C", False, True]]]) is None
    kernel, args = precompile.resolve(["softgfx.clear.mark_blocks", ["int64"]])
    assert precompile.qualified_name(kernel) == "softgfx.clear.mark_blocks" and args == (types.int64,)


def test_compiles_from_the_end_and_skips_what_is_cached():
    names = ["softgfx.clear.fill_blocks", "softgfx.clear.mark_blocks", "softgfx.clear.copy_blocks",
             "softgfx.merge.blend_ordered", "softgfx.merge.write_visible"]
    entries = [[n, ["int64"]] for n in names] + [["softgfx.gone.kernel", []]]
    saved = {"softgfx.clear.mark_blocks"}   # an earlier run's
    compiled = []

    def cached(kernel, args):
        return precompile.qualified_name(kernel) in saved

    def compile(kernel, args):
        name = precompile.qualified_name(kernel)
        compiled.append(name)
        saved.add(name)
        if name == "softgfx.clear.copy_blocks":   # meanwhile the program beside saved the first one
            saved.add("softgfx.clear.fill_blocks")

    assert precompile.compile_backwards(entries, cached=cached, compile=compile) == 3
    assert compiled == ["softgfx.merge.write_visible", "softgfx.merge.blend_ordered", "softgfx.clear.copy_blocks"]

    compiled.clear()
    saved.clear()
    asked = []
    assert precompile.compile_backwards(entries, cached=cached, compile=compile,
                                        keep_going=lambda: asked.append(1) or len(asked) <= 2) == 2
    assert compiled == ["softgfx.merge.write_visible", "softgfx.merge.blend_ordered"]


def test_the_helper_fills_an_empty_cache(tmp_path):
    """python -m softgfx.precompile compiles a list into numba's cache (an out-of-date entry is
    passed over), and a later process loads those kernels from it."""
    shipped = {name: args for name, args in precompile.load(ROOT / "game" / "kernel_signatures.json")}
    from softgfx.programs.basic import DEPTH_ONLY
    listed = [precompile.qualified_name(DEPTH_ONLY.vertex), "softgfx.clear.mark_blocks"]
    entries = [[n, shipped[n]] for n in listed] + [["softgfx.gone.kernel", ["int64"]]]
    path = tmp_path / "list.json"
    precompile.save(path, entries)
    cache = tmp_path / "numba-cache"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "softgfx.precompile", str(path)], env=env, cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    out = run_python(f"""
from softgfx import precompile
entries = precompile.load({str(path)!r})
print(precompile.missing(entries), [precompile.in_cache(*r) for r in map(precompile.resolve, entries[:2])])
""", env={"NUMBA_CACHE_DIR": str(cache)})
    assert out.split("\n")[0] == "[] [True, True]"


def test_helper_command_line_errors(tmp_path):
    assert precompile.main([]) == 2
    assert precompile.main([str(tmp_path / "missing.json")]) == 2


def test_when_a_helper_starts(tmp_path, monkeypatch):
    started = []

    class FakeProcess:
        def __init__(self, argv, **kwargs):
            started.append((argv, kwargs))

        def poll(self):
            return 0

    monkeypatch.setattr(precompile.subprocess, "Popen", FakeProcess)
    path = tmp_path / "list.json"
    precompile.save(path, [["softgfx.clear.mark_blocks", ["int64"]]])
    monkeypatch.setattr(precompile, "missing", lambda entries: [])
    assert precompile.start_helper(path, cores=2) is None                 # nothing to compile
    monkeypatch.setattr(precompile, "missing", lambda entries: ["softgfx.clear.mark_blocks"])
    assert precompile.start_helper(path, cores=1) is None                 # one core: no help
    assert precompile.start_helper(tmp_path / "missing.json", cores=2) is None
    monkeypatch.setenv("SOFTGFX_COMPILE_HELPER", "0")
    assert precompile.start_helper(path, cores=2) is None
    monkeypatch.delenv("SOFTGFX_COMPILE_HELPER")
    assert not started
    assert isinstance(precompile.start_helper(path, cores=2), FakeProcess)
    (argv, kwargs), = started
    assert argv == [sys.executable, "-m", "softgfx.precompile", str(path), str(os.getpid())]
    assert kwargs["env"]["NUMBA_CACHE_DIR"] == os.environ["NUMBA_CACHE_DIR"]
    precompile.stop_helpers()


def test_the_game_starts_a_helper_with_its_renderer(monkeypatch):
    import game.kernel_signatures as ks
    from game.renderer_setup import make_renderer
    calls = []
    monkeypatch.setattr(ks, "start_compile_helper", lambda: calls.append(1))
    make_renderer(32, 18)
    assert calls == [1]
    make_renderer(32, 18, factory=lambda w, h, **kw: object())   # a stand-in renderer: no helper
    assert calls == [1]


def test_the_game_kernel_list_is_up_to_date():
    """The list names what the game's start calls now (python -m game.kernel_signatures rewrites
    it); out of date, a first run's compile would only be slower."""
    from game.kernel_signatures import LIST_PATH, record
    assert precompile.load(LIST_PATH) == record(), \
        "game/kernel_signatures.json is out of date: run python -m game.kernel_signatures"


def test_recorder_and_timer_nest():
    """A SignatureRecorder inside a KernelTimer (both intercept kernel calls): each sees the calls
    made while it is active, and each exit puts back the call it found."""
    import numpy as np

    from bench.kernel_timer import KernelTimer
    from softgfx import jit
    from softgfx.shade_cache import prefix_sum_2d
    plain = jit.Kernel.__call__
    with KernelTimer() as timer:
        outer = jit.Kernel.__call__
        with precompile.SignatureRecorder() as recorder:
            jit.zero_fill(np.ones(3))                   # a helper, not a registered kernel: not seen
            prefix_sum_2d(np.zeros((2, 3), np.uint8))
            prefix_sum_2d(np.zeros((4, 1), np.uint8))   # the same types: listed once
        assert jit.Kernel.__call__ is outer
        prefix_sum_2d(np.zeros((2, 3), np.uint8))
    assert jit.Kernel.__call__ is plain
    assert recorder.entries == [["softgfx.shade_cache.prefix_sum_2d", [["array", "uint8", 2, "C", False, True]]]]
    assert [name for name, _, _ in timer.events] == ["shade_cache.prefix_sum_2d"] * 3
