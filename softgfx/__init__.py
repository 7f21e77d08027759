"""softgfx: a deterministic CPU tile rasterizer in numba. See README.md and docs/ARCHITECTURE.md.

Importing softgfx points numba's on-disk kernel cache at a directory named after a hash of the
sources that compiled code can depend on. numba only notices edits to a kernel's own file, not to
the helpers it inlines or the constants it reads from other files; keying the whole cache on those
files means a changed helper can never be served stale machine code. They are the modules of
softgfx and, when installed beside it, game that hold numba code, and every module of the two that
those import (a kernel reads globals only from modules its own imports); an edit elsewhere (the
game's window loop, its frame's draw list) keeps the compiled kernels.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
from pathlib import Path

_KEPT_CACHES = 3
_PACKAGES = ("softgfx", "game")
# Modules holding compiled code: kernels, helpers, and shader functions (softgfx.shader compiles them).
_NUMBA_CODE = re.compile(rb"(\bnjit\b|@kernel\b|\bprange\b|\bshader_program\b)")
_IMPORT = re.compile(rb"^[ \t]*(?:from[ \t]+([.\w]+)[ \t]+import[ \t]+([\w, \t()]+)|import[ \t]+([.\w, \t]+))",
                     re.MULTILINE)


def _module_name(root: Path, f: Path) -> str:
    parts = list(f.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported(name: str, is_package: bool, source: bytes, known: dict) -> set:
    """The project modules whose names `source` (module `name`) imports, at any level of the file."""
    out = set()
    package = name if is_package else name.rpartition(".")[0]
    for m in _IMPORT.finditer(source):
        if m.group(3) is not None:
            bases = [b.strip().split(" ")[0] for b in m.group(3).decode().split(",")]
            names = []
        else:
            bases = [m.group(1).decode()]
            names = [n.strip().split(" ")[0] for n in m.group(2).decode().strip("() \t").split(",")]
        for base in bases:
            if base.startswith("."):
                dots = len(base) - len(base.lstrip("."))
                anchor = package.split(".")[:len(package.split(".")) - dots + 1]
                base = ".".join(anchor + ([base.lstrip(".")] if base.lstrip(".") else []))
            # The modules whose globals the importer takes: `from a.b import c` reads a.b (or the
            # submodule a.b.c). The packages a and a.b also run on import, but lend it nothing.
            submodules = [f"{base}.{n}" for n in names if f"{base}.{n}" in known]
            out.update(submodules)
            if base in known and len(submodules) < len(names) or not names and base in known:
                out.add(base)
    return out


def _source_hash(root: Path | None = None) -> str:
    """The hash of the kernels' sources under `root` (the directory holding softgfx)."""
    root = Path(__file__).resolve().parent.parent if root is None else Path(root)
    files = {}
    for pkg in _PACKAGES:
        if (root / pkg).is_dir():
            for f in sorted((root / pkg).rglob("*.py")):
                files[_module_name(root, f)] = f
    sources = {name: f.read_bytes() for name, f in files.items()}
    todo = [name for name, src in sources.items() if _NUMBA_CODE.search(src)]
    needed = set(todo)
    while todo:
        name = todo.pop()
        for dep in _imported(name, files[name].name == "__init__.py", sources[name], files):
            if dep not in needed:
                needed.add(dep)
                todo.append(dep)
    h = hashlib.sha256()
    for name in sorted(needed):
        h.update(str(files[name].relative_to(root)).encode())
        h.update(sources[name])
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
