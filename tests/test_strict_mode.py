"""SOFTGFX_TESTS_STRICT (set by .ci/run): a skip of any kind fails the run instead."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent

SKIPPING = '''
import pytest

def test_skips_in_its_body():
    pytest.skip("no Xvfb")

@pytest.mark.skipif(True, reason="no xdotool")
def test_skipped_by_a_marker():
    pass

def test_passes():
    pass
'''


def run_pytest(tmp_path, strict):
    (tmp_path / "test_sample.py").write_text(SKIPPING)
    env = dict(os.environ, PYTHONPATH=f"{TESTS}{os.pathsep}{ROOT}")
    env.pop("SOFTGFX_TESTS_STRICT", None)
    if strict:
        env["SOFTGFX_TESTS_STRICT"] = "1"
    # tests/conftest.py loaded as a plugin, so its hooks apply to the sample outside tests/.
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "conftest", "-p", "no:cacheprovider",
                           "--rootdir", str(tmp_path), "-c", os.devnull, str(tmp_path / "test_sample.py")],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)


@pytest.mark.parametrize("strict", [False, True])
def test_skips_fail_only_under_the_strict_variable(tmp_path, strict):
    proc = run_pytest(tmp_path, strict)
    if strict:
        assert proc.returncode == 1, proc.stdout[-2000:]
        assert "1 failed, 1 passed, 1 error" in proc.stdout, proc.stdout[-2000:]   # (a marker skips in setup)
        assert "allows no skips: no Xvfb" in proc.stdout and "no xdotool" in proc.stdout
    else:
        assert proc.returncode == 0, proc.stdout[-2000:]
        assert "1 passed, 2 skipped" in proc.stdout, proc.stdout[-2000:]


def test_ci_sets_the_strict_variable():
    assert "export SOFTGFX_TESTS_STRICT=1" in (ROOT / ".ci" / "run").read_text()
