"""softgfx: a deterministic CPU tile rasterizer in numba. See README.md and docs/ARCHITECTURE.md.

Importing softgfx points numba's on-disk kernel cache at a directory named after a hash of the
project's sources (softgfx and, when installed beside it, game). numba only notices edits to a
kernel's own file, not to the helpers it inlines from other files; keying the whole cache on every
source file means a changed helper can never be served stale machine code.
"""
from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

_KEPT_CACHES = 3


def _source_hash() -> str:
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for pkg in (here, here.parent / "game"):
        if not pkg.is_dir():
            continue
        for f in sorted(pkg.rglob("*.py")):
            h.update(str(f.relative_to(here.parent)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _kernel_cache_dir() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "softgfx" / "numba"
    return base / _source_hash()


def _prune(current: Path) -> None:
    try:
        dirs = sorted((d for d in current.parent.iterdir() if d.is_dir() and d != current),
                      key=lambda d: d.stat().st_mtime, reverse=True)
        for old in dirs[_KEPT_CACHES - 1:]:
            shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass


if "NUMBA_CACHE_DIR" not in os.environ:
    _dir = _kernel_cache_dir()
    try:
        _dir.mkdir(parents=True, exist_ok=True)
        os.utime(_dir)
        _prune(_dir)
        os.environ["NUMBA_CACHE_DIR"] = str(_dir)
        import numba.core.config as _numba_config  # numba may already be imported: set it there too
        _numba_config.CACHE_DIR = str(_dir)
    except OSError:
        pass  # an unwritable home: numba falls back to __pycache__ next to the sources
