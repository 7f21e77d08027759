"""A disk cache for generated assets, so procedural textures and meshes are built only once.

``cached(name, version, seed, builder)`` returns ``builder(seed)``'s arrays, from an .npz file in the
user cache directory when one exists for exactly (name, version, seed), otherwise by calling the
builder and storing its result. Bump ``version`` whenever the builder's output changes.

Where: ``$SPACEFLIGHT_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/spaceflight`` (when that is an
absolute path, as the XDG spec requires), else ``~/.cache/spaceflight``.

Robustness, because a cache must never be the reason the game fails to start:
- writes are atomic (a temporary file in the same directory, then ``os.replace``), so a reader
  never sees half a file, even with two processes building the same asset;
- a file that cannot be read, is truncated or corrupt, or was written for another key is rebuilt;
- a directory that cannot be created or written to skips caching, with one warning per directory.
"""
from __future__ import annotations

import hashlib
import os
import re
import tempfile
import warnings
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

__all__ = ["AssetCacheWarning", "cached", "cache_dir", "cache_path", "flatten_arrays"]

_KEY_FIELD = "__cache_key__"


class AssetCacheWarning(RuntimeWarning):
    """The cache could not be used (the game goes on without it)."""

_warned_dirs: set[str] = set()


def cache_dir() -> Path:
    """The directory the cache uses now (read from the environment on every call)."""
    override = os.environ.get("SPACEFLIGHT_CACHE_DIR")
    if override:
        return Path(override).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and os.path.isabs(xdg):
        return Path(xdg) / "spaceflight"
    return Path.home() / ".cache" / "spaceflight"


def _key(name: str, version, seed: int) -> str:
    return f"{name}\x1f{version}\x1f{seed}"


def cache_path(name: str, version, seed: int) -> Path:
    """The file that holds (name, version, seed): a readable stem plus a hash of the exact key."""
    _check_key(name, version, seed)
    readable = re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{name}-v{version}-s{seed}")[:80]
    digest = hashlib.sha256(_key(name, version, seed).encode("utf-8")).hexdigest()[:12]
    return cache_dir() / f"{readable}-{digest}.npz"


def _check_key(name, version, seed) -> None:
    if not isinstance(name, str) or not name:
        raise TypeError(f"cache name must be a non-empty str, got {name!r}")
    if isinstance(version, bool) or not isinstance(version, (int, str)):
        raise TypeError(f"cache version must be an int or str, got {version!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"cache seed must be an int, got {seed!r}")


def flatten_arrays(tree: Mapping, prefix: str = "") -> dict[str, np.ndarray]:
    """Flatten nested dicts of arrays into one dict whose keys join the levels with '/'.

    {'a': {'b': x}, 'c': y} -> {'a/b': x, 'c': y}. Keys must be non-empty str without '/', and
    leaves arrays of numbers or booleans (object arrays would need pickling, which is refused).
    """
    if not isinstance(tree, Mapping):
        raise TypeError(f"asset builder must return a dict of arrays, got {type(tree).__name__}")
    flat: dict[str, np.ndarray] = {}
    for key, value in tree.items():
        if not isinstance(key, str) or not key or "/" in key:
            raise ValueError(f"asset array names must be non-empty str without '/', got {key!r}")
        full = prefix + key
        if full == _KEY_FIELD:
            raise ValueError(f"{_KEY_FIELD!r} is reserved by the cache")
        if isinstance(value, Mapping):
            flat.update(flatten_arrays(value, full + "/"))
            continue
        array = np.asarray(value)
        if array.dtype.kind not in "biufc":
            raise TypeError(f"asset array {full!r} must be numeric or boolean, got {array.dtype}")
        flat[full] = array
    return flat


def _read(path: Path, key: str) -> dict[str, np.ndarray] | None:
    """The arrays stored at path for key, or None when the file is absent, unreadable or stale."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            if _KEY_FIELD not in npz.files or str(npz[_KEY_FIELD]) != key:
                return None
            return {k: npz[k] for k in npz.files if k != _KEY_FIELD}
    except FileNotFoundError:
        return None
    except Exception:  # truncated, corrupt, not an npz at all...: never fatal, build it again
        return None


def _warn_once(directory: Path, error: BaseException) -> None:
    where = str(directory)
    if where not in _warned_dirs:
        _warned_dirs.add(where)
        warnings.warn(f"asset cache disabled for {where}: {error}", AssetCacheWarning, stacklevel=3)


def _write(path: Path, key: str, arrays: dict[str, np.ndarray]) -> None:
    """Store arrays at path atomically; on failure warn once for the directory and carry on."""
    directory = path.parent
    tmp_name = None
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=path.stem + ".", suffix=".tmp", dir=directory)
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **{_KEY_FIELD: np.array(key)}, **arrays)
        os.replace(tmp_name, path)
        tmp_name = None
    except OSError as error:
        _warn_once(directory, error)
    finally:
        if tmp_name is not None:
            try:
                os.unlink(tmp_name)
            except OSError:
                pass


def cached(name: str, version, seed: int,
           builder: Callable[[int], Mapping]) -> dict[str, np.ndarray]:
    """The arrays of ``builder(seed)``, flattened with '/' keys, from the disk cache when possible.

    ``builder`` is called only on a miss (no file, an unreadable or corrupt file, or one written
    for another key), with ``seed`` as its only argument, and must return a (possibly nested)
    dict of arrays. The result is the same dict on a hit and on a miss. ``version`` (an int or
    str) is compared as text, so 2 and "2" are the same version.
    """
    _check_key(name, version, seed)
    key = _key(name, version, int(seed))
    path = cache_path(name, version, int(seed))
    stored = _read(path, key)
    if stored is not None:
        return stored
    arrays = flatten_arrays(builder(int(seed)))
    _write(path, key, arrays)
    return arrays
