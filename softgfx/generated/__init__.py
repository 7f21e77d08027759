"""The batch kernels softgfx.shader writes for shader programs, one module per program.

The modules are not in the source tree: they live in the user's cache directory (`directory()`),
which this package's search path includes, so that they import by name (the compile helper
imports kernels by name) and numba's disk cache keeps their machine code between runs.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


def directory() -> Path:
    """Where generated modules are written: $XDG_CACHE_HOME/softgfx/programs (default
    ~/.cache/softgfx/programs), or a per-user temporary directory when that cannot be made."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "softgfx" / "programs"
    try:
        base.mkdir(parents=True, exist_ok=True)
        if os.access(base, os.W_OK):
            return base
    except OSError:
        pass
    fallback = Path(tempfile.gettempdir()) / f"softgfx-programs-{os.getuid() if hasattr(os, 'getuid') else 0}"
    fallback.mkdir(parents=True, exist_ok=True)
    return fallback


__path__.append(str(directory()))  # noqa: F821 (a package's __path__)
