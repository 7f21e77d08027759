"""game.render_thread: renders on a worker thread (or in line) behind one interface, and the
main loop presenting a frame while the next one renders."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from game.window_loop import GameApp
from game.frame_log import FrameLog, FrameRecord
from game.render_thread import (
    InlineRenders, RenderThread, available_kernel_threads, window_kernel_threads,
)
from game.sim import TickInput, World

WAIT = 10.0     # seconds a test double waits for the other thread before it gives up


class TickRenderer:
    """Renders the world's tick into a tiny image and notes the thread it ran on."""

    def __init__(self):
        self.threads = []
        self.numba_threads = []

    def render(self, world):
        import numba
        self.threads.append(threading.get_ident())
        self.numba_threads.append(numba.get_num_threads())
        return np.full((2, 3, 3), world.tick % 256, np.uint8)


class Broken:
    def render(self, world):
        raise RuntimeError("the renderer broke")


@pytest.mark.parametrize("kind", [InlineRenders, RenderThread])
def test_both_kinds_render_the_world_and_time_it(kind):
    renderer = TickRenderer()
    renders = kind(renderer)
    try:
        world = World(1)
        for tick in range(3):
            renders.start(world)
            assert renders.busy
            done = renders.finish()
            assert not renders.busy
            assert int(done.image[0, 0, 0]) == tick and done.ended >= done.started >= 0.0
            assert done.render_ms == pytest.approx((done.ended - done.started) * 1e3)
            world.step(TickInput())
    finally:
        renders.close()
    on_caller = all(t == threading.get_ident() for t in renderer.threads)
    assert on_caller == (kind is InlineRenders)
    assert len(set(renderer.threads)) == 1          # a worker thread, always the same one


@pytest.mark.parametrize("kind", [InlineRenders, RenderThread])
def test_misuse_and_render_errors_are_reported(kind):
    renders = kind(Broken())
    try:
        with pytest.raises(RuntimeError, match="no render in flight"):
            renders.finish()
        renders.start(World(1))
        with pytest.raises(RuntimeError, match="already in flight"):
            renders.start(World(1))
        with pytest.raises(RuntimeError, match="the renderer broke"):
            renders.finish()
        assert not renders.busy
    finally:
        renders.close()


def test_the_worker_uses_the_kernel_thread_count_it_is_given():
    renderer = TickRenderer()
    renders = RenderThread(renderer, kernel_threads=1)
    try:
        renders.start(World(1))
        renders.finish()
    finally:
        renders.close()
    assert renderer.numba_threads == [1]
    assert renders.kernel_threads == 1
    for bad in (0, available_kernel_threads() + 1):
        with pytest.raises(ValueError, match="kernel threads must be"):
            RenderThread(renderer, kernel_threads=bad)


def test_the_window_leaves_the_display_a_core():
    assert window_kernel_threads(cores=2, pool=2) == 1
    assert window_kernel_threads(cores=1, pool=1) == 1
    assert window_kernel_threads(cores=8, pool=8) == 7
    assert window_kernel_threads(cores=8, pool=2) == 2
    assert 1 <= window_kernel_threads() <= available_kernel_threads()


def test_a_present_that_overlaps_the_next_render_counts_once():
    r = FrameRecord(frame=1, tick=1, ticks=1, at=0.0, poll_ms=0.5, tick_ms=0.5, render_ms=10.0,
                    present_ms=6.0, overlap_ms=5.0)
    assert r.work_ms == pytest.approx(12.0)
    assert FrameRecord(frame=1, tick=1, ticks=1, at=0.0, poll_ms=0.5, tick_ms=0.5,
                       render_ms=10.0, present_ms=6.0).work_ms == pytest.approx(17.0)


class Clock:
    def __init__(self):
        self.t = 100.0
        self.lock = threading.Lock()

    def __call__(self):
        with self.lock:
            return self.t

    def advance(self, dt):
        with self.lock:
            self.t += dt


class HandshakeRenderer:
    """Slow (each render costs `cost` s of the clock, so the loop is always behind), and each
    render after the first waits until the display has presented the frame before it: the loop
    only gets on if it presents while the next render runs."""

    def __init__(self, clock, cost=0.05):
        self.clock, self.cost = clock, cost
        self.presented = threading.Event()
        self.renders = 0
        self.waited_in_vain = 0
        self.width, self.height, self.profiler = 3, 2, None

    def render(self, world):
        self.renders += 1
        if self.renders > 1:
            if not self.presented.wait(WAIT):
                self.waited_in_vain += 1
            self.presented.clear()
        self.clock.advance(self.cost)
        return np.full((2, 3, 3), world.tick % 256, np.uint8)


class RecordingDisplay:
    name = "recording"
    closed = False
    fullscreen = False
    window_size = (30, 20)

    def __init__(self, renderer, renders_of):
        self.renderer = renderer
        self.renders_of = renders_of
        self.shown = []                 # (tick in the image, render in flight while presenting)

    def poll(self, sink):
        pass

    def present(self, frame, blocks=()):
        self.shown.append((int(frame[0, 0, 0]), self.renders_of().busy))
        self.renderer.presented.set()

    def set_fullscreen(self, on):
        pass


def test_behind_the_loop_presents_each_frame_while_the_next_renders():
    clock = Clock()
    renderer = HandshakeRenderer(clock)
    app = None
    display = RecordingDisplay(renderer, lambda: app.renders)
    log = FrameLog(1 / 60)
    app = GameApp(World(5), display, renderer, clock=clock, sleep=clock.advance,
                  best_score_path=False, render_thread=True, frame_log=log)
    try:
        for _ in range(12):
            assert app.run_frame()
    finally:
        app.renders.close()
    assert renderer.waited_in_vain == 0
    ticks = [tick for tick, _ in display.shown]
    assert ticks == sorted(set(ticks))          # every frame once, in order
    assert len(ticks) >= 10
    # the first frame is shown at once; after it, each frame beside the next render
    assert display.shown[0][1] is False
    assert all(busy for _, busy in display.shown[1:])
    assert [r.tick for r in log.records] == ticks
    assert all(r.overlap_ms >= 0.0 for r in log.records)


def test_ahead_of_time_each_frame_is_shown_as_soon_as_it_is_rendered():
    clock = Clock()
    renderer = TickRenderer()
    shown = []

    class Display(RecordingDisplay):
        def present(self, frame, blocks=()):
            shown.append((int(frame[0, 0, 0]), app.world.tick, app.renders.busy))

    app = None
    app = GameApp(World(5), Display(renderer, None), renderer, clock=clock,
                  sleep=clock.advance, best_score_path=False, render_thread=True)
    try:
        for _ in range(10):
            app.run_frame()
    finally:
        app.renders.close()
    assert len(shown) >= 8
    # the frame shown is the world as it is now, and no render is in flight while it is shown
    assert all(image == tick and not busy for image, tick, busy in shown)


def test_the_render_thread_gives_the_same_bits_with_one_kernel_thread():
    from game.render import GameRenderer
    from game.sim import Autopilot
    world, pilot = World(4), Autopilot(4)
    for _ in range(120):
        world.step(pilot.decide(world))
    inline = GameRenderer(64, 36).render(world)
    renders = RenderThread(GameRenderer(64, 36), kernel_threads=1)
    try:
        renders.start(world)
        threaded = renders.finish().image
    finally:
        renders.close()
    assert np.array_equal(inline, threaded)


def test_render_threads_flag_is_checked(capsys, tmp_path, monkeypatch):
    from game.cli import main
    with pytest.raises(SystemExit) as info:
        main(["--headless", "--frames", "2", "--out", str(tmp_path / "x.png"),
              "--render-threads", "1"])
    assert info.value.code == 2
    assert "--render-threads is for the window" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--render-threads", "0"])
    capsys.readouterr()
    import game.display
    monkeypatch.setattr(game.display, "display_server_available", lambda: True)
    assert main(["--render-threads", str(available_kernel_threads() + 1)]) == 2
    err = capsys.readouterr().err
    assert "--render-threads" in err and "NUMBA_NUM_THREADS" in err and len(err.splitlines()) == 1


class PollCountingDisplay(RecordingDisplay):
    """Counts polls; after `close_after` polls it closes the game (None: never)."""

    def __init__(self, close_after=None):
        self.polls = 0
        self.polled_enough = threading.Event()
        self.close_after = close_after
        self.shown = []

    def poll(self, sink):
        self.polls += 1
        if self.polls >= 3:
            self.polled_enough.set()
        if self.close_after is not None and self.polls >= self.close_after:
            sink.request_close()

    def present(self, frame, blocks=()):
        self.shown.append(tuple(blocks))


class SlowFirstRender:
    """The first render (a first run's compile) ends only when `release` is set."""

    width, height, profiler = 4, 3, None

    def __init__(self, release):
        self.release = release
        self.renders = 0

    def render(self, world):
        self.renders += 1
        if self.renders == 1:
            self.release.wait(WAIT)
        return np.zeros((3, 4, 3), np.uint8)


def test_the_window_is_serviced_while_the_warm_up_renders():
    display = PollCountingDisplay()
    renderer = SlowFirstRender(display.polled_enough)   # ends once the window was polled 3 times
    app = GameApp(World(5), display, renderer, best_score_path=False, render_thread=True,
                  warm_up_renders=2)
    try:
        app.warm_up()
    finally:
        app.renders.close()
    assert display.polled_enough.is_set() and renderer.renders == 2


def test_closing_the_window_during_the_warm_up_quits_at_once():
    release = threading.Event()
    display = PollCountingDisplay(close_after=2)
    renderer = SlowFirstRender(release)                 # would take WAIT seconds
    app = GameApp(World(5), display, renderer, best_score_path=False, render_thread=True,
                  warm_up_renders=3)
    began = time.monotonic()
    try:
        assert app.run() == 0
        assert time.monotonic() - began < WAIT / 2      # did not wait for the render
        assert renderer.renders == 1 and app.frames_presented == 0
    finally:
        release.set()


def test_the_loading_screen_counts_the_kernels_compiled(monkeypatch):
    from softgfx import jit
    missing = [["a", "b", "c"]]
    monkeypatch.setattr(jit, "compiling", lambda: True)
    monkeypatch.setattr(jit, "uncompiled", lambda: list(missing[0]))
    display = PollCountingDisplay()

    class CompilingRenderer(SlowFirstRender):
        def render(self, world):
            if self.renders == 0:
                display.polled_enough.wait(WAIT)
                missing[0] = ["c"]                     # two kernels compiled meanwhile
                give_up = time.monotonic() + WAIT
                while time.monotonic() < give_up and not any(
                        "2 compiled" in line for blocks in display.shown for block in blocks
                        for line in block.lines):
                    time.sleep(0.02)
            self.renders += 1
            return np.zeros((3, 4, 3), np.uint8)

    app = GameApp(World(5), display, CompilingRenderer(None), best_score_path=False,
                  render_thread=True, warm_up_renders=1)
    try:
        app.warm_up()
    finally:
        app.renders.close()
    lines = [line for blocks in display.shown for block in blocks for line in block.lines]
    assert "compiling the render kernels (first run only)" in lines
    assert any(line.startswith("2 compiled") for line in lines)
