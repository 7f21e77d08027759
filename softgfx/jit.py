"""Kernel compilation: one decorator for every entry kernel, and a notice before the first compile.

Entry kernels (those called from Python) are declared with `@kernel(...)`: numba `njit` with the
on-disk cache on, fastmath off (determinism: no reassociation or fused multiply-adds) and the GIL
released while they run (`nogil`), so that another Python thread (the game's display, presenting
the previous frame) runs beside a render instead of waiting for each kernel to end. Helpers on
a per-pixel or per-triangle path are `@inlined` (LLVM copies them into every caller) or
`@refcount_free` (a call of their own: the per-row loops softgfx.shader writes, the texel-by-
texel sampler); both are compiled without numba's reference counting, whose atomic increments
and decrements of the arrays' counts around each call cost more than a bilinear sample and, from
two threads on the same texture, bounce its cache line between cores. Helpers that allocate are
`@allocating`. A plain `@njit(cache=True, error_model="numpy")` helper takes the flags of the
caller that compiles it first: those are called from kernels, or are meant to go with their
caller (Perlin noise's parts, inlined with `pnoise3`).

Every kernel and helper uses numba's "numpy" error model: a float division by zero gives inf or
NaN, as in GLSL, instead of raising ZeroDivisionError. The code inside `prange` loops always runs
under that model, and numba compiles a helper once per signature under the model of whichever
caller compiled it first; with one model everywhere, a one-thread path and a parallel path of the
same work (softgfx.setup's small draws) cannot differ in what a degenerate input does.
"""
from __future__ import annotations

import contextlib
import gc
import os
import sys

from numba import njit

ERROR_MODEL = "numpy"
_REGISTRY: list = []
_announced = False


def kernel(parallel: bool = False, **options):
    """Decorator: a cached, non-fastmath numba kernel that releases the GIL, registered for
    `announce_compile`."""
    if options.get("fastmath"):
        raise ValueError("softgfx kernels must not use fastmath (it breaks bit-exact determinism)")
    if options.setdefault("error_model", ERROR_MODEL) != ERROR_MODEL:
        raise ValueError(f"softgfx kernels use numba's {ERROR_MODEL!r} error model (see the module docstring)")

    options.setdefault("nogil", True)

    def wrap(fn):
        k = Kernel(njit(cache=True, parallel=parallel, **options)(fn))
        _REGISTRY.append(k)
        return k

    return wrap


def refcount_free(fn):
    """Decorator: a cached numba helper compiled without reference counting (numba's NRT), for
    code called once a fragment. It borrows the arrays it is given and must not allocate any
    (numba refuses to compile an allocation there, with a TypingError: "Only accept returning of
    array passed into the function as argument"). It stays a call of its own in the machine code."""
    return njit(cache=True, error_model=ERROR_MODEL, _nrt=False, forceinline=False)(fn)


def allocating(fn):
    """Decorator: a cached helper that may allocate arrays (numba's reference counting on), a call
    of its own in the machine code, whichever decorator its callers have."""
    return njit(cache=True, error_model=ERROR_MODEL, _nrt=True, forceinline=False)(fn)


def inlined(fn):
    """Decorator: a `refcount_free` helper that LLVM inlines into every caller's machine code.

    numba compiles it once per signature, as a function of its own; LLVM then copies it into
    each call site (its `alwaysinline` attribute). numba's `inline="always"` copies the helper's
    numba IR into each call site instead and types every copy again, which multiplied the compile
    time of callers with many sites; the arithmetic, and so the bits, are the same. (numba passes `forceinline` and
    `_nrt` on to helpers a function calls that do not set them: softgfx's decorators set both.)"""
    return njit(cache=True, error_model=ERROR_MODEL, _nrt=False, forceinline=True)(fn)


class Kernel:
    """A numba dispatcher that, on its first call, announces a compile if its cache is empty."""

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self.__name__ = dispatcher.__name__
        self.__doc__ = dispatcher.__doc__
        self._first = True

    def __call__(self, *args):
        if self._first:
            self._first = False
            if not self.is_cached():
                announce_compile()
        return self.dispatcher(*args)

    def is_cached(self) -> bool:
        index = getattr(getattr(self.dispatcher, "_cache", None), "_cache_file", None)
        return index is not None and os.path.exists(index._index_path)

    def __getattr__(self, name):
        return getattr(self.dispatcher, name)


@contextlib.contextmanager
def calls_intercepted(wrapper):
    """While active, a call of any registered kernel runs `wrapper(call, kernel, *args)` instead,
    where `call(kernel, *args)` makes the call as usual (timers, recorders: bench.kernel_timer,
    softgfx.precompile). Interceptions nest; each exit puts back what its entry found."""
    original = Kernel.__call__

    def intercepted(kernel, *args):
        return wrapper(original, kernel, *args)

    Kernel.__call__ = intercepted
    try:
        yield
    finally:
        Kernel.__call__ = original


@njit(cache=True, error_model=ERROR_MODEL)
def zero_fill(a):
    """a[:] = 0 for a 1-D array, in a plain loop, for parallel kernels: there numba turns
    `np.zeros`, `np.ones` and whole-array expressions into parallel loops of their own, each a
    wake-up of every thread (measured: 4 us a call with 2 threads, most of a small draw's kernel)."""
    for i in range(a.shape[0]):
        a[i] = 0


def registered_kernels() -> list:
    return list(_REGISTRY)


def uncompiled() -> list[str]:
    """Qualified names of registered kernels that have no entry in numba's on-disk cache yet."""
    return [f"{k.py_func.__module__}.{k.__name__}" for k in _REGISTRY if not k.is_cached()]


def announce_compile(stream=None) -> bool:
    """Print one line, once per process, that kernels are being compiled; returns whether it printed."""
    global _announced
    if _announced:
        return False
    _announced = True
    print(f"softgfx: compiling render kernels with numba (first run only, up to a minute or two; later "
          f"runs load them from the cache in {_cache_location()})...", file=stream or sys.stderr, flush=True)
    return True


def compiling() -> bool:
    """Whether this process has begun compiling kernels (the notice of `announce_compile` was
    printed): a first run, or edited sources."""
    return _announced


def _cache_location() -> str:
    return os.environ.get("NUMBA_CACHE_DIR") or "__pycache__ next to the sources"


def freeze_loaded_objects() -> int:
    """Collect garbage once, then take every object alive now out of the cyclic garbage collector's
    view (`gc.freeze`); returns how many there are.

    Call it once the kernels are loaded and the scene is built, before frames are timed: loaded
    numba kernels are about 110,000 Python objects, and each of Python's full collections, which come
    every so often, walked all of them (23 ms measured on the benchmark flight: more than a frame at
    60 fps). Frozen objects are never collected, so call it where what is alive stays alive."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()

