"""Compiling ahead in a second process, so that a first run's compile uses two cores.

numba compiles one kernel at a time, on one core, when the kernel is first called (a first run of
the game: about two minutes here, one kernel after another). The kernels a program needs, and the
argument types they are called with, are the same from run to run, so they can be written down
(`SignatureRecorder`, saved with `save`) and compiled by another process meanwhile:
`start_helper(list)` starts `python -m softgfx.precompile LIST`, which compiles the list from its
end towards its start and saves each kernel to numba's on-disk cache, while this process compiles
from the start as it goes. A kernel the helper has saved is loaded from the cache when this
process first calls it; the helper skips the kernels this process has already saved, so the two
meet in the middle (at most the kernel they meet at is compiled twice).
Nothing else changes: the machine code is the same either way (numba compiles the same function
for the same types), and a list that is out of date only costs time (what it lacks is compiled
on first call, as without a helper; what it names in vain is compiled for nothing).

A list is JSON: {"format": 1, "kernels": [[qualified name, [argument type, ...]], ...]} in the
order of first use. Argument types are written as numba types are built: a scalar by its name
("float32", "int64", "bool"), an array as ["array", dtype, ndim, layout, readonly, aligned], a
tuple as ["tuple", [item, ...]], None as "none".
"""
from __future__ import annotations

import atexit
import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

FORMAT = 1
DISABLE_VARIABLE = "SOFTGFX_COMPILE_HELPER"
"""Set to 0 in the environment, no helper is started (the compile then runs in one process)."""
HELPER_NICENESS = 10
"""The helper runs at a lower priority: once the program itself is done compiling and plays, a
helper still compiling its list's far end must not take the core from it."""


class SignatureError(ValueError):
    """An argument type that a list cannot hold, or a list that cannot be read."""


# ----------------------------------------------------------------------------- argument types

def encode_type(t) -> object:
    """A numba argument type as JSON data (see the module docstring); SignatureError for a type a
    list cannot hold."""
    from numba.core import types
    if isinstance(t, types.Array):
        if not isinstance(t.dtype, (types.Integer, types.Float, types.Boolean)):
            raise SignatureError(f"arrays of {t.dtype} cannot be listed")
        return ["array", t.dtype.name, t.ndim, t.layout, not t.mutable, bool(t.aligned)]
    if isinstance(t, (types.Integer, types.Float, types.Boolean)):
        return t.name
    if isinstance(t, types.BaseTuple) and not isinstance(t, types.BaseNamedTuple):
        return ["tuple", [encode_type(item) for item in t]]
    if t == types.none:
        return "none"
    raise SignatureError(f"argument type {t} ({type(t).__name__}) cannot be listed")


def decode_type(data):
    """The numba type `encode_type` wrote; SignatureError if the data describes none."""
    from numba.core import types
    if data == "none":
        return types.none
    if isinstance(data, str):
        t = getattr(types, data, None)
        if not isinstance(t, (types.Integer, types.Float, types.Boolean)):
            raise SignatureError(f"unknown scalar type {data!r}")
        return t
    if isinstance(data, list) and len(data) == 6 and data[0] == "array":
        _, dtype, ndim, layout, readonly, aligned = data
        if (not isinstance(ndim, int) or isinstance(ndim, bool) or not 0 <= ndim <= 32
                or layout not in ("C", "F", "A") or not isinstance(readonly, bool) or not isinstance(aligned, bool)):
            raise SignatureError(f"bad array type {data!r}")
        return types.Array(decode_type(dtype), ndim, layout, readonly=readonly, aligned=aligned)
    if isinstance(data, list) and len(data) == 2 and data[0] == "tuple" and isinstance(data[1], list):
        return types.Tuple([decode_type(item) for item in data[1]])
    raise SignatureError(f"bad argument type {data!r}")


# ----------------------------------------------------------------------------- recording

class SignatureRecorder:
    """While active, notes every registered kernel's first call with each set of argument types,
    in order: `entries` is [[qualified name, [encoded type, ...]], ...] (see softgfx.jit)."""

    def __init__(self):
        self.entries: list = []
        self._seen: set = set()
        self._interception = None

    def __enter__(self) -> "SignatureRecorder":
        from . import jit
        entries, seen = self.entries, self._seen

        def recording_call(call, kernel, *args):
            types = tuple(kernel.dispatcher.typeof_pyval(a) for a in args)
            if (kernel, types) not in seen:
                seen.add((kernel, types))
                entries.append([qualified_name(kernel), [encode_type(t) for t in types]])
            return call(kernel, *args)

        self._interception = jit.calls_intercepted(recording_call)
        self._interception.__enter__()
        return self

    def __exit__(self, *exc) -> bool:
        if self._interception is not None:
            self._interception.__exit__(None, None, None)
            self._interception = None
        return False


def qualified_name(kernel) -> str:
    return f"{kernel.py_func.__module__}.{kernel.__name__}"


def save(path, entries: list) -> None:
    text = json.dumps({"format": FORMAT, "kernels": entries}, indent=None, separators=(",", ":"))
    # one kernel per line: a change to the list reads as a diff of the kernels that changed
    text = text.replace('"kernels":[[', '"kernels":[\n[').replace("]],[", "]],\n[")
    Path(path).write_text(text + "\n")


def load(path) -> list:
    """The entries of a list file; SignatureError if it is not one."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise SignatureError(f"cannot read the kernel list {path}: {e}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT or not isinstance(data.get("kernels"), list):
        raise SignatureError(f"{path} is not a kernel list of format {FORMAT}")
    for entry in data["kernels"]:
        if not (isinstance(entry, list) and len(entry) == 2 and isinstance(entry[0], str)
                and isinstance(entry[1], list)):
            raise SignatureError(f"{path}: bad entry {entry!r}")
    return data["kernels"]


# ----------------------------------------------------------------------------- compiling

def resolve(entry):
    """(kernel, argument types) of an entry (the kernel: a softgfx.jit.Kernel, its module
    imported), or None if this version of the code has no such kernel (or the name is not one of
    softgfx's kernels) or the types cannot be read (an out-of-date list)."""
    from .jit import Kernel
    name, args = entry
    module, _, func = name.rpartition(".")
    try:
        kernel = getattr(importlib.import_module(module), func)
        types = tuple(decode_type(a) for a in args)
    except (ImportError, AttributeError, SignatureError):
        return None
    return (kernel, types) if isinstance(kernel, Kernel) else None


def in_cache(kernel, types) -> bool:
    """Whether numba's on-disk cache holds `kernel` compiled for `types`."""
    dispatcher = kernel.dispatcher
    cache = getattr(dispatcher, "_cache", None)
    if cache is None or not kernel.is_cached():
        return False
    try:
        return cache.load_overload(types, dispatcher.targetctx) is not None
    except Exception:   # a half-written or foreign entry: numba would compile it again
        return False


def compile_backwards(entries: list, *, cached=None, compile=None, keep_going=None) -> int:
    """Compile the entries from the last to the first, each into numba's on-disk cache, skipping
    those the cache already holds when they come up (the program beside, going the other way,
    saved them; or an earlier run did); returns how many were compiled. `keep_going()` is asked
    before each compile (False: stop there).

    `cached(kernel, types)` and `compile(kernel, types)` default to numba's cache and compiler."""
    cached = cached or in_cache
    compile = compile or (lambda kernel, types: kernel.dispatcher.compile(types))
    done = 0
    for entry in reversed(entries):
        r = resolve(entry)
        if r is None or cached(*r):
            continue
        if keep_going is not None and not keep_going():
            break
        compile(*r)
        done += 1
    return done


def missing(entries: list) -> list:
    """The kernels of a list (qualified names, each once) that have no entry in numba's cache."""
    out = []
    for r in (resolve(e) for e in entries):
        if r is not None and not r[0].is_cached():
            name = qualified_name(r[0])
            if name not in out:
                out.append(name)
    return out


def usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


_helpers: list = []


def start_helper(path, *, cores: int | None = None) -> subprocess.Popen | None:
    """Start `python -m softgfx.precompile path` beside this process when it is worth it: the list
    can be read, some of its kernels are not in numba's cache, there are two cores or more, and
    the environment does not say SOFTGFX_COMPILE_HELPER=0.
    Returns the process (it ends by itself, and is stopped when this process exits), or None.
    The helper uses this process's numba cache (NUMBA_CACHE_DIR, which importing softgfx sets)."""
    if os.environ.get(DISABLE_VARIABLE, "") == "0":
        return None
    try:
        entries = load(path)
    except SignatureError:
        return None
    if (cores if cores is not None else usable_cores()) < 2 or not missing(entries):
        return None
    try:
        helper = subprocess.Popen([sys.executable, "-m", "softgfx.precompile", str(path), str(os.getpid())],
                                  stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, env=dict(os.environ))
    except OSError:
        return None
    if not _helpers:
        atexit.register(stop_helpers)
    _helpers.append(helper)
    return helper


def stop_helpers() -> None:
    """Stop the helpers this process started that are still compiling."""
    while _helpers:
        helper = _helpers.pop()
        if helper.poll() is None:
            helper.terminate()
            try:
                helper.wait(5)
            except subprocess.TimeoutExpired:
                helper.kill()


def main(argv=None) -> int:
    """python -m softgfx.precompile LIST [PARENT_PID]: compile LIST backwards (compile_backwards);
    with PARENT_PID, stop once that process has ended."""
    argv = sys.argv[1:] if argv is None else argv
    if not 1 <= len(argv) <= 2:
        print("usage: python -m softgfx.precompile KERNEL_LIST.json [PARENT_PID]", file=sys.stderr)
        return 2
    try:
        entries = load(argv[0])
    except SignatureError as e:
        print(f"softgfx.precompile: {e}", file=sys.stderr)
        return 2
    parent = int(argv[1]) if len(argv) == 2 and argv[1].isdigit() else None
    try:
        os.nice(HELPER_NICENESS)
    except (AttributeError, OSError):
        pass
    compile_backwards(entries, keep_going=(lambda: os.getppid() == parent) if parent else None)
    return 0


if __name__ == "__main__":
    sys.exit(main())
