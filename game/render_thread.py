"""Where the game's frames are rendered: on a worker thread beside the display, or in line.

The display (pyglet on software OpenGL, or Tk) must be driven from the main thread, and showing a
frame costs a few milliseconds of CPU (upload, scale, swap: 3-6 ms with Mesa's llvmpipe at the
default window size). softgfx's kernels release the GIL while they run, so a render on another
thread goes on while the main thread presents the frame before it: the game's loop
(game.window_loop.GameApp) starts the next render, presents the last one, then waits for the render.

Both classes here have the same interface:
- start(world): begin rendering `world`, which must not change until finish() returns (the
  renderer only reads it);
- finish() -> RenderedFrame: wait for that render; a render's exception is raised here;
- wait(timeout) -> bool: whether finish() would return at once, after waiting up to timeout s
  (the window handles its events meanwhile while a first run compiles the kernels);
- close(): stop the worker.
`concurrent` says whether a render runs while the caller does something else.
"""

from __future__ import annotations

import os
import queue
import threading
import time
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RenderedFrame:
    """A finished render: the image and when the render began and ended (the loop's clock, s)."""

    image: np.ndarray
    started: float
    ended: float

    @property
    def render_ms(self) -> float:
        return (self.ended - self.started) * 1e3


def available_kernel_threads() -> int:
    """The most threads a render's kernels can use: numba's pool (NUMBA_NUM_THREADS)."""
    import numba
    return int(numba.config.NUMBA_NUM_THREADS)


def window_kernel_threads(cores: int | None = None, pool: int | None = None) -> int:
    """The window's default thread count for the kernels: every usable core but one, which is
    left to the display, and at least one (at most numba's pool).

    Measured on 2 cores at the default 345x194, replaying 30 s of the autopilot under Xvfb with
    Mesa's llvmpipe: with 2 kernel threads the display's threads and numba's second thread (which
    spins between kernels) fought over the cores, the render took 15.1 ms and the present 9.0 ms,
    and 63 frames missed a tick (58.0 fps); with 1, the render took 13.2 ms beside a 7.2 ms present
    and the loop held 60 fps (3 frames missed a tick) with 78% of the machine idle."""
    if cores is None:
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if pool is None:
        pool = available_kernel_threads()
    return max(1, min(int(pool), int(cores or 1) - 1))


class _Renders:
    concurrent = False

    def __init__(self, renderer, clock=time.perf_counter):
        self.renderer = renderer
        self.clock = clock
        self._pending = None

    def _render(self, world) -> RenderedFrame:
        started = self.clock()
        image = self.renderer.render(world)
        return RenderedFrame(image, started, self.clock())

    @property
    def busy(self) -> bool:
        """Whether a render was started and not finished."""
        return self._pending is not None

    def start(self, world) -> None:
        if self._pending is not None:
            raise RuntimeError("a render is already in flight: finish() it first")
        self._pending = self._begin(world)

    def finish(self) -> RenderedFrame:
        if self._pending is None:
            raise RuntimeError("no render in flight: start() one first")
        pending = self._pending
        self._wait(pending, None)      # interrupted here, the render stays in flight (see close)
        self._pending = None
        return self._result(pending)


class InlineRenders(_Renders):
    """Renders on the caller's thread, inside finish()."""

    def _begin(self, world):
        return world

    def _wait(self, world, timeout) -> bool:
        return True

    def _result(self, world) -> RenderedFrame:
        return self._render(world)

    def wait(self, timeout: float) -> bool:
        """Whether finish() would return without waiting for a render (always: it renders)."""
        return True

    def close(self) -> None:
        self._pending = None


class _Job:
    __slots__ = ("world", "done", "frame", "error")

    def __init__(self, world):
        self.world = world
        self.done = threading.Event()
        self.frame = None
        self.error = None


class RenderThread(_Renders):
    """Renders on one worker thread (always the same one: numba's thread pool is made once for it).

    kernel_threads: how many threads the renders' parallel kernels use (numba.set_num_threads on
    the worker; None: numba's default). Fewer than the cores leaves the display a core of its own;
    the frames are the same bits whatever the count.

    The worker is a daemon thread: a render still in flight when the program ends (a first run's
    compile, a minute or more, when the window is closed during it) does not keep the process
    alive."""

    concurrent = True

    def __init__(self, renderer, clock=time.perf_counter, kernel_threads: int | None = None):
        super().__init__(renderer, clock)
        if kernel_threads is not None:
            pool = available_kernel_threads()
            if not 1 <= kernel_threads <= pool:
                raise ValueError(f"kernel threads must be 1..{pool} (numba's pool, "
                                 f"NUMBA_NUM_THREADS), got {kernel_threads!r}")
            kernel_threads = int(kernel_threads)
        self.kernel_threads = kernel_threads
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._worker = threading.Thread(target=self._serve, name="softgfx-render", daemon=True)
        self._worker.start()

    def _serve(self) -> None:
        setup_error = None
        if self.kernel_threads is not None:
            try:
                import numba
                numba.set_num_threads(self.kernel_threads)
            except BaseException as e:            # reported by the first render's finish()
                setup_error = e
        while True:
            job = self._jobs.get()
            if job is None:
                return
            try:
                if setup_error is not None:
                    raise setup_error
                job.frame = self._render(job.world)
            except BaseException as e:            # noqa: BLE001 (raised again by finish())
                job.error = e
            finally:
                job.world = None
                job.done.set()

    def _begin(self, world):
        job = _Job(world)
        self._jobs.put(job)
        return job

    def _wait(self, job, timeout) -> bool:
        return job.done.wait(timeout)

    def _result(self, job) -> RenderedFrame:
        if job.error is not None:
            raise job.error
        return job.frame

    def wait(self, timeout: float) -> bool:
        """Wait up to `timeout` seconds for the render in flight; whether finish() would now
        return at once (True also when none is in flight)."""
        return self._pending is None or self._wait(self._pending, timeout)

    def close(self) -> None:
        """Stop the worker: at once when it is idle; a render still in flight is left to end
        on its own (its result is dropped)."""
        in_flight, self._pending = self._pending, None
        self._jobs.put(None)
        if in_flight is None:
            self._worker.join()
