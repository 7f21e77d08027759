#!/usr/bin/env python3
"""One entry point that sets itself up: `python3 run.py play|test|demo|bench|figures [args...]`.

On first use it creates a virtual environment in .venv and installs the project into it (with the
test tools for `test`); later runs reuse it and reinstall only when pyproject.toml changes. Only
Python 3.11+ and pip are needed.
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
COMMANDS = {
    "play": ["-m", "game"],
    "demo": ["-m", "softgfx.demo"],
    "figures": ["-m", "game.figures"],
    "bench": ["-m", "bench"],
    "test": ["-m", "pytest"],
}


def venv_python() -> Path:
    return VENV / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def ensure_environment(extras: str) -> Path:
    if sys.version_info < (3, 11):
        sys.exit(f"run.py: Python 3.11 or newer is needed, this is {sys.version.split()[0]}")
    py = venv_python()
    if not py.exists():
        print(f"run.py: creating a virtual environment in {VENV} ...", file=sys.stderr, flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    stamp_file = VENV / f".installed-{extras or 'base'}"
    stamp = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    if not stamp_file.exists() or stamp_file.read_text() != stamp:
        print("run.py: installing dependencies (numpy, numba, Pillow, pyglet"
              + (", test tools" if extras else "") + ") ...", file=sys.stderr, flush=True)
        target = f".[{extras}]" if extras else "."
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                        "-e", target], cwd=ROOT, check=True)
        stamp_file.write_text(stamp)
    return py


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in COMMANDS:
        print(__doc__, file=sys.stderr)
        return 2
    cmd, rest = argv[0], argv[1:]
    extras = {"test": "test", "bench": "bench"}.get(cmd, "")
    py = ensure_environment(extras)
    env = dict(os.environ)
    if cmd == "play":  # so that the game names its headless command the way the user started it
        env["SPACEFLIGHT_LAUNCHER"] = f"python3 {Path(sys.argv[0]).name} play"
    return subprocess.call([str(py), *COMMANDS[cmd], *rest], cwd=ROOT if cmd == "test" else None, env=env)


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except KeyboardInterrupt:
        sys.exit(130)
