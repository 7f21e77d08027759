"""Shared test fixtures: the golden-image harness and helpers to run code in fresh processes."""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
GOLDEN_DIR = Path(__file__).resolve().parent / "golden"
FAILURE_DIR = Path(__file__).resolve().parent / "_failures"

# CI (.ci/run) sets SOFTGFX_TESTS_STRICT=1: then every skip (a missing Xvfb or xdotool, a
# permission that does not hold, an import that failed) is reported as a failure, so that a run
# that tested less than the suite says so. Locally a skip stays a skip.
STRICT = os.environ.get("SOFTGFX_TESTS_STRICT", "") not in ("", "0")

# Hypothesis with a fixed profile: the same examples on every run and machine (derandomize), no
# example database (nothing carried over between runs), no deadline (the first example of a test
# can wait for a kernel to load or compile).
try:
    from hypothesis import HealthCheck, Phase, settings as _hypothesis_settings
except ImportError:   # (declared in the test extra; the tests that use it import it themselves)
    pass
else:
    _hypothesis_settings.register_profile(
        "softgfx", derandomize=True, database=None, deadline=None, print_blob=True,
        suppress_health_check=[HealthCheck.too_slow])
    # (the same without shrinking: for trying deliberate breaks, where a failure is expected and
    # shrinking every failing property would take minutes)
    _hypothesis_settings.register_profile(
        "softgfx-no-shrink", parent=_hypothesis_settings.get_profile("softgfx"),
        phases=[p for p in Phase if p != Phase.shrink])
    _hypothesis_settings.load_profile(os.environ.get("SOFTGFX_HYPOTHESIS_PROFILE", "softgfx"))


def pytest_sessionstart(session):
    """On a fresh clone the first tests compile the kernels (minutes): the game's compile helper
    (softgfx.precompile) compiles its kernel list meanwhile, in a second process, on a second core."""
    from game.kernel_signatures import start_compile_helper
    start_compile_helper()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under SOFTGFX_TESTS_STRICT, a skipped test (in setup, its body or teardown) fails."""
    outcome = yield
    report = outcome.get_result()
    if STRICT and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        reason = reason.removeprefix("Skipped: ")
        report.outcome = "failed"
        report.longrepr = f"skipped, and SOFTGFX_TESTS_STRICT=1 allows no skips: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    """Under SOFTGFX_TESTS_STRICT, a module skipped whole at import (importorskip) fails too."""
    outcome = yield
    report = outcome.get_result()
    if STRICT and report.skipped:
        report.outcome = "failed"
        report.longrepr = f"collection skipped, and SOFTGFX_TESTS_STRICT=1 allows no skips: {report.longrepr}"


def pytest_addoption(parser):
    parser.addoption("--regen-golden", action="store_true", default=False,
                     help="rewrite tests/golden/*.png from the current renderer instead of comparing")


class Golden:
    """Pixel-exact comparison of uint8 RGB(A) images against tests/golden/<name>.png."""

    def __init__(self, regen: bool):
        self.regen = regen

    def check(self, name: str, image: np.ndarray) -> None:
        from PIL import Image
        image = np.ascontiguousarray(image)
        assert image.dtype == np.uint8 and image.ndim == 3, "golden images are uint8 (H, W, C)"
        path = GOLDEN_DIR / f"{name}.png"
        if self.regen:
            GOLDEN_DIR.mkdir(parents=True, exist_ok=True)
            Image.fromarray(image).save(path)
            return
        if not path.exists():
            pytest.fail(f"no golden image {path}; run pytest with --regen-golden to create it "
                        f"(and give the reason in the commit message)")
        expected = np.asarray(Image.open(path))
        if expected.shape == image.shape and np.array_equal(expected, image):
            return
        out = FAILURE_DIR / name
        out.mkdir(parents=True, exist_ok=True)
        Image.fromarray(expected).save(out / "expected.png")
        Image.fromarray(image).save(out / "actual.png")
        if expected.shape == image.shape:
            diff = np.abs(expected.astype(np.int16) - image.astype(np.int16)).max(axis=2)
            vis = np.where(diff > 0, 255, 0).astype(np.uint8)
            Image.fromarray(vis).save(out / "diff.png")
            detail = f"{int((diff > 0).sum())} pixels differ, max difference {int(diff.max())}"
        else:
            detail = f"shape {image.shape} != expected {expected.shape}"
        pytest.fail(f"golden image '{name}' mismatch: {detail}; expected/actual/diff images in {out}")


@pytest.fixture
def golden(request) -> Golden:
    return Golden(request.config.getoption("--regen-golden"))


def run_python(code: str, env: dict | None = None, timeout: float = 600) -> str:
    """Run `code` in a fresh interpreter (repo root on the path); returns its stdout, fails on error."""
    full_env = dict(os.environ)
    full_env["PYTHONPATH"] = str(ROOT) + os.pathsep + full_env.get("PYTHONPATH", "")
    full_env.update(env or {})
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full_env,
                          timeout=timeout, cwd=ROOT)
    if proc.returncode != 0:
        pytest.fail(f"subprocess failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc.stdout


def digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()
