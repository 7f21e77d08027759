"""The batch kernels softgfx.shader writes for shader programs, one module per program.

The modules are not in the source tree: they live in the user's cache directory (`DIRECTORY`),
which this package's search path includes, so that they import by name (the compile helper
imports kernels by name) and numba's disk cache keeps their machine code between runs.
"""
from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path


def _directory() -> Path:
    """$XDG_CACHE_HOME/softgfx/programs (default ~/.cache/softgfx/programs) if it can be made and
    written; else a private temporary directory of this process (its modules are then compiled
    again in each process)."""
    try:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "softgfx" / "programs"
        base.mkdir(parents=True, exist_ok=True)
        st = base.stat()
        # Only a directory of this user that others cannot write: its modules are imported.
        if (os.access(base, os.W_OK) and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
                and (not hasattr(os, "getuid") or st.st_uid == os.getuid())):
            return base
    except (OSError, RuntimeError):
        pass
    return Path(tempfile.mkdtemp(prefix="softgfx-programs-"))


DIRECTORY = _directory()
__path__.append(str(DIRECTORY))  # noqa: F821 (a package's __path__)
