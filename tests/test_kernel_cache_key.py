"""The numba cache directory's key (softgfx._source_hash): it changes with every source compiled
code can depend on, and only with those, so that editing the game's loop keeps the kernels."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import softgfx

ROOT = Path(softgfx.__file__).resolve().parent.parent


@pytest.fixture
def tree(tmp_path):
    for pkg in ("softgfx", "game"):
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path


def _edit(path: Path, text: str = "\n# an edit\n") -> None:
    path.write_text(path.read_text() + text)


def test_the_key_is_the_same_for_the_same_sources(tree):
    assert softgfx._source_hash(tree) == softgfx._source_hash(ROOT)


@pytest.mark.parametrize("path", [
    "softgfx/raster.py",                   # a kernel's own module
    "softgfx/setup.py",                    # constants and helpers that kernels of other modules import
    "game/render/programs/surface.py",     # a game shader
    "game/render/scene.py",                # the constants the game's shaders import
    "softgfx/targets.py",                  # imported by a kernel module (pipeline)
    "softgfx/blocks.py",                   # the block size kernels of several modules import
])
def test_an_edit_that_compiled_code_can_see_changes_the_key(tree, path):
    before = softgfx._source_hash(tree)
    _edit(tree / path)
    assert softgfx._source_hash(tree) != before


@pytest.mark.parametrize("path", [
    "game/window_loop.py", "game/session.py", "game/headless.py", "game/render/frame.py", "game/sim/world.py", "softgfx/demo.py",
])
def test_an_edit_no_kernel_can_see_keeps_the_key(tree, path):
    before = softgfx._source_hash(tree)
    _edit(tree / path)
    assert softgfx._source_hash(tree) == before


def test_a_module_that_starts_importing_a_constant_module_pulls_it_in(tree):
    """The closure follows imports anywhere in a file, relative ones included."""
    before = softgfx._source_hash(tree)
    _edit(tree / "game/sim/constants.py")
    assert softgfx._source_hash(tree) == before            # no kernel reads it ...
    _edit(tree / "game/render/programs/sprite.py", "\ndef _later():\n    from ...sim import constants\n")
    with_import = softgfx._source_hash(tree)
    _edit(tree / "game/sim/constants.py", "\n# a second edit\n")
    assert softgfx._source_hash(tree) != with_import       # ... until a shader imports it
