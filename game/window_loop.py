"""The game in a window: GameApp, the interactive loop around a Session.

Before the clock starts, WARM_UP_RENDERS frames of a scratch world are rendered behind the loading
screen (game.warm_up), so that every kernel is loaded from numba's cache before play. The
simulation then runs at a fixed 60 Hz (game.sim.DT) whatever the frame rate. Each frame:
1. the display's events are handled: keys go to the InputLatch (game.input), commands (P, F3,
   F11, Esc) act;
2. FixedStepScheduler (game.pacing) says how many ticks are due since the last frame; the session
   runs that many (game.session.Session.advance), each with the latch's next TickInput. When
   frames are slow the ticks catch up, at most MAX_CATCH_UP_STEPS per frame; a larger backlog is
   dropped (the game slows down for a moment instead of freezing while it catches up), and
   counted;
3. if any tick ran, the renderer draws the world (it only reads it) and the display shows the
   frame with its text overlays; then the loop sleeps until the next tick is due.

The window renders on a worker thread (game.render_thread; softgfx's kernels release the GIL), and
when the loop is behind (presenting a frame at once would end after the next tick is due) the frame
waits for the next loop, which starts its render first and presents the waiting frame beside it:
the display's few milliseconds of software OpenGL then run while the next frame renders, not
after it. Ahead of time, each frame is shown as soon as it is rendered. The world is stepped only
while no render is in flight.

Input is never lost: a key pressed and released between two ticks still counts for the next
tick (a tap of SPACE fires, a tap of an arrow moves the ship one tick), see InputLatch.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass

from game import overlay
from game.frame_log import FrameRecord
from game.input import (
    ACTION_FULLSCREEN, ACTION_PAUSE, ACTION_QUIT, ACTION_STATS, GAME_ACTIONS, InputLatch,
)
from game.pacing import MAX_CATCH_UP_STEPS, FixedStepScheduler, RateMeter
from game.render_thread import InlineRenders, RenderThread
from game.session import Session, replay_input
from game.sim import DT
from game.terminal import EXIT_OK
from game.warm_up import warm_up_worlds

LOADING_POLL = 0.1
"""Seconds between two looks at the window's events while a warm-up render runs."""
STATS_REFRESH = 0.5
"""Seconds between two updates of the F3 numbers (readable, and text updates cost time)."""
DEBUG_STATE_INTERVAL = 1.0
"""Seconds between two writes of the --debug-state-file."""


@dataclass(frozen=True)
class _FrameToShow:
    """A rendered frame with its overlay text and what the frame log says about it."""

    image: object
    blocks: tuple
    tick: int
    ticks: int
    poll_ms: float
    tick_ms: float
    render_ms: float


class GameApp:
    """One game in a window: a Session (world, input, recording, best score, renderer) + display
    + the fixed-step loop above.

    world: the game.sim.World to play; display: a game.display.Display; renderer: has
    render(world) -> uint8 (h, w, 3) and may have a `profiler` (softgfx.profiler.Profiler).
    replay: a game.replay.Replay whose inputs drive the world instead of the keyboard.
    recorder: a game.replay.ReplayWriter that records the input of every tick.
    best_score_path: where to save the best score when a round raises it (None: default place;
    False: never save). clock/sleep: injectable for tests. debug_state_path: a JSON file with
    the state of the game, written every DEBUG_STATE_INTERVAL seconds and at exit. frame_log: a
    game.frame_log.FrameLog that gets a record of every frame shown. exit_at_replay_end: end the
    loop once the replay's last frame is shown (measurements). render_thread: render on a
    worker thread (game.render_thread.RenderThread), so that when the loop is behind, a frame is
    presented while the next one renders; off, everything runs on the caller's thread in turn.
    """

    def __init__(self, world, display, renderer, *, replay=None, recorder=None,
                 best_score_path=None, clock=time.perf_counter, sleep=time.sleep,
                 max_catch_up: int = MAX_CATCH_UP_STEPS, debug_state_path=None, frame_log=None,
                 warm_up_renders: int = 0, render_thread: bool = False,
                 kernel_threads: int | None = None, exit_at_replay_end: bool = False):
        self.display = display
        self.clock = clock
        self.sleep = sleep
        self.latch = InputLatch()
        self.replay = replay
        # The keyboard plays through the latch, unless a replay does.
        next_input = (self._latched_input if replay is None else replay_input(replay.inputs))
        self.session = Session(world, renderer, next_input, recorder=recorder,
                               best_score_path=best_score_path, can_restart=replay is None)
        self.scheduler = FixedStepScheduler(DT, max_catch_up, clock)
        self.paused = False
        self.show_stats = False
        self.quit_requested = False
        self.frame = None
        self.frames_presented = 0
        self.render_ms = 0.0
        self.present_ms = 0.0
        self._frame_rate = RateMeter()
        self._tick_rate = RateMeter()
        self._last_blocks = None
        self._stats = None                         # the F3 block shown, and when it was made
        self._stats_time = 0.0
        self._debug_state_path = debug_state_path
        self._next_debug_write = 0.0
        self.frame_log = frame_log                 # a game.frame_log.FrameLog, or None
        self.warm_up_renders = warm_up_renders     # see game.warm_up.WARM_UP_RENDERS
        self.renders = (RenderThread(renderer, clock, kernel_threads) if render_thread
                        else InlineRenders(renderer, clock))
        self._unshown = None                       # a _FrameToShow waiting for the next loop
        self.exit_at_replay_end = exit_at_replay_end
        self._started = clock()

    # The session's parts, by the names the loop (and its tests) use.
    @property
    def world(self):
        return self.session.world

    @property
    def renderer(self):
        return self.session.renderer

    @property
    def recorder(self):
        return self.session.recorder

    @property
    def replay_finished(self) -> bool:
        """Whether the replay has run out of ticks (never while the keyboard plays)."""
        return self.session.inputs_ended

    @property
    def lasers_fired(self) -> int:
        return self.session.lasers_fired

    # -- the display's sink: key actions and window events --

    def press(self, action: str) -> None:
        if action in GAME_ACTIONS:
            if self.replay is None:
                self.latch.press(action)
        elif action == ACTION_QUIT:
            self.quit_requested = True
        elif action == ACTION_PAUSE:
            self.toggle_pause()
        elif action == ACTION_STATS:
            self.show_stats = not self.show_stats
        elif action == ACTION_FULLSCREEN:
            self.display.set_fullscreen(not self.display.fullscreen)

    def release(self, action: str) -> None:
        if action in GAME_ACTIONS:
            self.latch.release(action)

    def release_all(self) -> None:
        self.latch.release_all()

    def request_close(self) -> None:
        self.quit_requested = True

    def toggle_pause(self) -> None:
        self.paused = not self.paused
        if self.paused:
            self.scheduler.pause()
        else:
            self.latch.drop_pending()
            self.scheduler.resume()

    # -- ticks --

    def _latched_input(self, world):
        return self.latch.next_tick_input()

    def tick(self, steps: int) -> int:
        """Run up to `steps` simulation ticks; returns how many ran (fewer at a replay's end)."""
        return self.session.advance(steps)

    # -- frames --

    def overlay_blocks(self) -> tuple:
        blocks = []
        world = self.world
        if self.show_stats:
            now = self.clock()
            if self._stats is None or (now >= self._stats_time + STATS_REFRESH
                                       and not self.paused):
                profiler = getattr(self.renderer, "profiler", None)
                sections = dict(profiler.last.get("sections", {})) if profiler is not None \
                    else {}
                self._stats = overlay.stats_block(
                    fps=self._frame_rate.rate(now), tick_rate=self._tick_rate.rate(now),
                    render_ms=self.render_ms, present_ms=self.present_ms, sections=sections,
                    internal_size=(getattr(self.renderer, "width", 0),
                                   getattr(self.renderer, "height", 0)),
                    window_size=self.display.window_size, display_name=self.display.name,
                    dropped_ticks=self.scheduler.dropped, tick=world.tick, seed=world.seed,
                    render_threads=getattr(self.renders, "kernel_threads", None))
                self._stats_time = now
            blocks.append(self._stats)
        else:
            self._stats = None
        if self.paused:
            blocks.append(overlay.pause_block())
        elif self.replay_finished:
            blocks.append(overlay.replay_end_block(world.tick))
        elif world.game_over:
            blocks.append(self.session.game_over_block())
        return tuple(blocks)

    def run_frame(self) -> bool:
        """One iteration of the main loop; False once the game should end."""
        t_poll = self.clock()
        self.display.poll(self)
        if self.quit_requested or self.display.closed:
            return False
        ran = 0
        t_tick = self.clock()
        if not self.paused and not self.replay_finished:
            ran = self.tick(self.scheduler.steps_due())
            if ran:
                self._tick_rate.add(self.clock(), ran)
        t_ticked = self.clock()
        first_frame = self.frame is None and self._unshown is None
        new_frame = ran > 0 or first_frame
        if new_frame:
            self.renders.start(self.world)        # the world stays as it is until finish()
        shown_beside = None
        if self._unshown is not None:             # the frame before, beside the new render
            shown_beside = self._show(self._unshown)
            self._unshown = None
        if new_frame:
            rendered = self.renders.finish()
            self.render_ms = rendered.render_ms
            if shown_beside is not None:
                self._log(*shown_beside, rendered)
            if first_frame:
                self.scheduler.restart()          # the game starts once it can be seen
            frame = _FrameToShow(rendered.image, self.overlay_blocks(), int(self.world.tick),
                                 max(ran, 1), (t_tick - t_poll) * 1e3, (t_ticked - t_tick) * 1e3,
                                 rendered.render_ms)
            if self._present_later(first_frame):
                self._unshown = frame             # shown by the next loop, beside its render
            else:
                self._log(*self._show(frame))
        elif shown_beside is not None:
            self._log(*shown_beside)
        else:
            blocks = self.overlay_blocks()
            if blocks != self._last_blocks or getattr(self.display, "needs_redraw", False):
                self._present(self.frame, blocks)
        if self._debug_state_path is not None and self.clock() >= self._next_debug_write:
            self.write_debug_state()
            self._next_debug_write = self.clock() + DEBUG_STATE_INTERVAL
        if self.replay_finished and self.exit_at_replay_end and self._unshown is None:
            return False                          # its last frame has been shown
        wait = self.scheduler.time_until_next()
        if wait > 0.0:
            self.sleep(min(wait, DT))
        return True

    def _present_later(self, first_frame: bool) -> bool:
        """Whether a frame just rendered waits for the next loop, to be presented while the next
        render runs: only with a render thread, and only when presenting it now would end after
        the next tick is due (the loop is behind; ahead of time, it is shown at once)."""
        if not self.renders.concurrent or first_frame or self.paused:
            return False
        return self.scheduler.time_until_next() * 1e3 <= self.present_ms

    def _present(self, image, blocks) -> tuple[float, float]:
        t0 = self.clock()
        self.display.present(image, blocks)
        t1 = self.clock()
        self.present_ms = (t1 - t0) * 1e3
        self._last_blocks = blocks
        return t0, t1

    def _show(self, frame: "_FrameToShow") -> tuple:
        """Present a new frame; returns what _log needs."""
        t0, t1 = self._present(frame.image, frame.blocks)
        self.frame = frame.image
        self.frames_presented += 1
        self._frame_rate.add(t1)
        return frame, self.frames_presented, t0, t1

    def _log(self, frame: "_FrameToShow", number: int, t0: float, t1: float,
             beside=None) -> None:
        """Log a frame shown from t0 to t1; `beside`: the RenderedFrame that ran meanwhile."""
        if self.frame_log is None:
            return
        overlap = 0.0
        if beside is not None:
            overlap = max(0.0, min(t1, beside.ended) - max(t0, beside.started))
        self.frame_log.add(FrameRecord(
            frame=number, tick=frame.tick, ticks=frame.ticks, at=t1 - self._started, poll_ms=frame.poll_ms,
            tick_ms=frame.tick_ms, render_ms=frame.render_ms, present_ms=(t1 - t0) * 1e3,
            overlap_ms=overlap * 1e3))

    def warm_up(self) -> None:
        """Render `warm_up_renders` frames of a scratch copy of the game's start and drop them
        (see game.warm_up); the clock starts afterwards. The game's world is not touched.
        With a render thread the window stays alive meanwhile (see _wait_keeping_the_window)."""
        if self.warm_up_renders <= 0:
            return
        for scratch in warm_up_worlds(self.world.seed, self.world.endless, self.warm_up_renders):
            if self.quit_requested:
                return
            self.renders.start(scratch)
            if not self._wait_keeping_the_window():
                return                            # closed while loading: the render is dropped
            self.renders.finish()
        self.scheduler.restart()
        self._started = self.clock()

    def _wait_keeping_the_window(self) -> bool:
        """Wait for the render in flight while the window's events are handled and, when kernels
        are being compiled (a first run: a minute or more), the loading screen counts them. False
        when the game was closed meanwhile (Esc, the window's close button, Ctrl+C)."""
        if self.renders.wait(LOADING_POLL):
            return True
        from softgfx import jit
        missing_at_start = len(jit.uncompiled())
        began = time.monotonic()
        shown = None
        while not self.renders.wait(LOADING_POLL):
            self.display.poll(self)
            if self.quit_requested or self.display.closed:
                return False
            block = None
            if jit.compiling():
                block = overlay.loading_block(missing_at_start - len(jit.uncompiled()),
                                      time.monotonic() - began)
            if block is not None and (block != shown or getattr(self.display, "needs_redraw", False)):
                self.display.present(self._loading_image(), (block,))
                shown = block
        return True

    def _loading_image(self):
        import numpy as np
        w, h = getattr(self.renderer, "width", 16), getattr(self.renderer, "height", 9)
        return np.zeros((h, w, 3), np.uint8)

    def run(self) -> int:
        """Play until the window is closed or Esc is pressed."""
        try:
            self.warm_up()
            from softgfx.jit import freeze_loaded_objects
            freeze_loaded_objects()   # no 23 ms full garbage collection over numba's objects mid-game
            while self.run_frame():
                pass
        finally:
            self.renders.close()
            if self.recorder is not None:
                self.recorder.close()
            if self._debug_state_path is not None:
                self.write_debug_state(exiting=True)
        return EXIT_OK

    def debug_state(self, exiting: bool = False) -> dict:
        """What the window tests look at: the ship, the score, the loop's counters."""
        world = self.world
        now = self.clock()
        return {
            "display": self.display.name, "exiting": exiting,
            "frames_presented": self.frames_presented, "fps": self._frame_rate.rate(now),
            "tick": world.tick, "dropped_ticks": self.scheduler.dropped,
            "ship_pos": [float(v) for v in world.ship_pos],
            "ship_pitch": world.ship_pitch, "ship_roll": world.ship_roll,
            "lasers_fired": self.lasers_fired,
            "lasers_active": int(world.las_active.sum()),
            "score": world.score, "best_score": world.best_score, "hull": world.hull,
            "game_over": world.game_over, "round_number": world.round_number,
            "paused": self.paused, "show_stats": self.show_stats,
            "fullscreen": bool(self.display.fullscreen),
            "window_size": list(self.display.window_size),
            "render_ms": self.render_ms, "present_ms": self.present_ms,
            "render_thread": self.renders.concurrent,
            "render_kernel_threads": getattr(self.renders, "kernel_threads", None),
            "replay_finished": self.replay_finished,
            "held": sorted(self.latch.held),
        }

    def write_debug_state(self, exiting: bool = False) -> None:
        path = os.fspath(self._debug_state_path)
        temp = f"{path}.tmp"
        with open(temp, "w", encoding="utf-8") as f:
            json.dump(self.debug_state(exiting), f)
        os.replace(temp, path)
