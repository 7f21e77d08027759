"""KernelTimer: times every call of a numba entry kernel, to tell kernel time from Python time.

softgfx declares every kernel called from Python with `softgfx.jit.kernel`, which wraps the numba
dispatcher in a `softgfx.jit.Kernel`. While a KernelTimer is active, every kernel call goes through
`softgfx.jit.calls_intercepted`, recording (kernel_name(kernel), start ns, end ns) around the call;
on exit the calls go straight again. The recorded time of a call includes numba's dispatch
(argument unboxing and type matching, a few microseconds); everything else a frame spends (the
interpreter, numpy, allocation) is "outside kernels". The timer itself adds two clock reads and a list append per
call (well under a microsecond).

If softgfx has no `calls_intercepted`, `available` is False and nothing is recorded.
"""
from __future__ import annotations

import re
import time


def kernel_name(kernel) -> str:
    """'<module>.<function>' of a kernel, e.g. 'surface.fragment', 'raster.raster_visibility'
    (the bare function names repeat: every shader program has a 'vertex' and a 'fragment')."""
    func = getattr(kernel, "py_func", None)
    module = getattr(func, "__module__", "") or ""
    # A shader program's generated module is named after its program and a hash: keep the name.
    module = re.sub(r"_[0-9a-f]{16}$", "", module.rsplit(".", 1)[-1])
    return f"{module}.{kernel.__name__}" if module else kernel.__name__


class KernelTimer:
    def __init__(self):
        self.events: list[tuple[str, int, int]] = []
        self.available = False
        self._interception = None

    def __enter__(self) -> "KernelTimer":
        try:
            from softgfx import jit
        except ImportError:
            return self
        intercept = getattr(jit, "calls_intercepted", None)
        if intercept is None:
            return self
        events, clock, names = self.events, time.perf_counter_ns, {}

        def timed_call(call, kernel, *args):
            t0 = clock()
            try:
                return call(kernel, *args)
            finally:
                t1 = clock()
                name = names.get(kernel)
                if name is None:
                    name = names[kernel] = kernel_name(kernel)
                events.append((name, t0, t1))

        self._interception = intercept(timed_call)
        self._interception.__enter__()
        self.available = True
        return self

    def __exit__(self, *exc) -> bool:
        if self._interception is not None:
            self._interception.__exit__(None, None, None)
            self._interception = None
        return False

    def take(self) -> list[tuple[str, int, int]]:
        """The events recorded since the last take (and forget them)."""
        out = self.events[:]
        self.events.clear()
        return out
