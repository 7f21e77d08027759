"""SpaceFlight's application: the command line (`python -m game`) and the interactive main loop.

The loop
--------
Before the clock starts, WARM_UP_RENDERS frames of a scratch world are rendered behind the loading
screen, so that every kernel is loaded from numba's cache before play. The simulation then runs at
a fixed 60 Hz (game.sim.DT) whatever the frame rate. Each frame:
1. the display's events are handled: keys go to the InputLatch, commands (P, F3, F11, Esc) act;
2. FixedStepScheduler says how many ticks are due since the last frame; that many World.step
   calls run, each with the latch's next TickInput. When frames are slow the ticks catch up,
   at most MAX_CATCH_UP_STEPS per frame; a larger backlog is dropped (the game slows down for a
   moment instead of freezing while it catches up), and counted;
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

Exit status: 0 normally (Ctrl+C in the terminal quits the window like Esc); 2 for bad arguments,
an unusable replay or output file, or no display (one line on stderr, no traceback); 130 for a
headless flight stopped with Ctrl+C; 1 for anything unexpected.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import secrets
import signal
import sys
import time
import warnings
from collections import deque
from dataclasses import dataclass

from game.frame_log import FrameLog, FrameRecord
from game.render_thread import InlineRenders, RenderThread
from game.display import (
    ACTION_DOWN, ACTION_FIRE, ACTION_FULLSCREEN, ACTION_LEFT, ACTION_PAUSE, ACTION_QUIT,
    ACTION_RESTART, ACTION_RIGHT, ACTION_STATS, ACTION_UP, DISPLAY_KINDS, GAME_ACTIONS,
    SCALE_MODES,
)
from game.sim import DT, EVENT_LASER_FIRED, EVENT_ROUND_STARTED, TickInput, World
from game.sim.tick_input import BIT_DOWN, BIT_FIRE, BIT_LEFT, BIT_RESTART, BIT_RIGHT, BIT_UP

DEFAULT_WINDOW_SIZE = (1036, 583)
"""The original's window: 1152x648 scaled by 0.9."""
DEFAULT_INTERNAL_SIZE = (345, 194)
"""Render resolution: a third of the window in each direction (an exact 3x scale-up). The renderer
takes 5-10 ms a frame there with 2 threads (`python -m bench --sizes 345x194`); in a window the
frame rate is capped by the 60 Hz simulation and shares the cores with the display's software
OpenGL (see game.render_thread). The display scales it up."""
DEFAULT_SCALE = "nearest"
"""Frame-to-window scaling: at the default exact 3x, nearest keeps the picture crisp and is the
cheapest (Tk: 0.6 ms against 4 ms for bilinear at 1036x583; pyglet: about the same either way)."""
MAX_CATCH_UP_STEPS = 8
"""At most this many simulation ticks per frame; a larger backlog is dropped."""
WARM_UP_RENDERS = 3
"""Frames rendered behind the loading screen before the clock starts, of a scratch world that
starts like the game's and flies a few ticks with the laser firing. The first loads most kernels
from numba's cache; the rest (damage comparison, shade-cache lookups, FXAA re-planning) are first
needed by a frame that differs from the one before, and cost the game's second frame 40-60 ms
(two or three missed ticks) without this. Renders are exact whatever the caches hold, so what is
shown afterwards is the same bits."""
WARM_UP_TICKS = 2
"""Ticks the scratch world flies between two warm-up frames."""
LOADING_POLL = 0.1
"""Seconds between two looks at the window's events while a warm-up render runs."""
STATS_REFRESH = 0.5
"""Seconds between two updates of the F3 numbers (readable, and text updates cost time)."""
DEBUG_STATE_INTERVAL = 1.0
"""Seconds between two writes of the --debug-state-file."""
MAX_SIZE = 8192
MIN_INTERNAL_SIZE = 16
# How to fly without a window, in the words the user started us with (run.py says how it did).
HEADLESS_COMMAND = (os.environ.get("SPACEFLIGHT_LAUNCHER", "python -m game")
                    + " --headless --frames 600 --out flight.gif")

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2

_MOVE_BITS = ((ACTION_UP, BIT_UP), (ACTION_DOWN, BIT_DOWN), (ACTION_LEFT, BIT_LEFT),
              (ACTION_RIGHT, BIT_RIGHT))
_EDGE_BITS = ((ACTION_FIRE, BIT_FIRE), (ACTION_RESTART, BIT_RESTART))


def say(message: str) -> None:
    """One line for the user on stderr."""
    print(f"spaceflight: {message}", file=sys.stderr, flush=True)


# -- input ----------------------------------------------------------------------------------------

class InputLatch:
    """Key events between ticks -> one TickInput per tick, so that no key press is ever lost.

    press()/release() may come at any time (several per tick, or none for many ticks);
    next_tick_input() is called once per simulation tick.

    - Movement keys: held during a tick if held when it starts, or pressed at any moment since
      the previous tick (a tap shorter than a tick still moves the ship for one tick).
    - SPACE and R act on key-down edges inside World.step, which sees only what each tick holds.
      So each press is latched (up to MAX_PENDING) and delivered as its own edge: "held" for one
      tick, with a "released" tick put in between when the previous tick already held the key.
      A press and release between two ticks thus fires once, and two quick taps fire twice.
    """

    MAX_PENDING = 4

    def __init__(self):
        self._held: set[str] = set()
        self._tapped: set[str] = set()
        self._pending = {ACTION_FIRE: 0, ACTION_RESTART: 0}
        self._last_sent = {ACTION_FIRE: False, ACTION_RESTART: False}

    def press(self, action: str) -> None:
        if action not in GAME_ACTIONS:
            raise ValueError(f"not a game action: {action!r}")
        if action in self._held:
            return                               # auto-repeat: not a new press
        self._held.add(action)
        self._tapped.add(action)
        if action in self._pending:
            self._pending[action] = min(self._pending[action] + 1, self.MAX_PENDING)

    def release(self, action: str) -> None:
        self._held.discard(action)

    def release_all(self) -> None:
        self._held.clear()

    def drop_pending(self) -> None:
        """Forget taps not yet delivered (after a pause: presses made while paused do nothing)."""
        self._tapped.clear()
        for action in self._pending:
            self._pending[action] = 0

    @property
    def held(self) -> frozenset:
        return frozenset(self._held)

    def next_tick_input(self) -> TickInput:
        bits = 0
        for action, bit in _MOVE_BITS:
            if action in self._held or action in self._tapped:
                bits |= bit
        for action, bit in _EDGE_BITS:
            if self._pending[action] > 0:
                if self._last_sent[action]:
                    sent = False                 # a released tick first, so the press is an edge
                else:
                    sent = True
                    self._pending[action] -= 1
            else:
                sent = action in self._held
            self._last_sent[action] = sent
            if sent:
                bits |= bit
        self._tapped.clear()
        return TickInput.from_bits(bits)


# -- time -----------------------------------------------------------------------------------------

class FixedStepScheduler:
    """How many fixed ticks of `dt` are due at each frame, against a clock (seconds, float).

    Tick k (k = 1, 2, ...) is due at origin + k * dt. steps_due() returns the ticks due since
    the last call, at most max_steps; when more are due, the backlog is dropped (counted in
    `dropped`) and the schedule restarts from now. pause()/resume() stop and restart the
    schedule without a burst of catch-up ticks afterwards.
    """

    def __init__(self, dt: float = DT, max_steps: int = MAX_CATCH_UP_STEPS,
                 clock=time.perf_counter):
        if not dt > 0.0:
            raise ValueError(f"dt must be positive, got {dt!r}")
        if max_steps < 1:
            raise ValueError(f"max_steps must be at least 1, got {max_steps!r}")
        self.dt = float(dt)
        self.max_steps = int(max_steps)
        self.clock = clock
        self.ticks = 0                           # ticks handed out since the origin
        self.dropped = 0                         # ticks dropped in total
        self._origin = clock()
        self._paused = False

    def steps_due(self) -> int:
        if self._paused:
            return 0
        now = self.clock()
        # ticks due by now: the largest k with origin + k * dt <= now (the same expression as in
        # time_until_next, so the two never disagree about float rounding)
        k = int((now - self._origin) / self.dt)
        while self._origin + (k + 1) * self.dt <= now:
            k += 1
        while k > 0 and self._origin + k * self.dt > now:
            k -= 1
        due = k - self.ticks
        if due <= 0:
            return 0
        if due > self.max_steps:
            self.dropped += due - self.max_steps
            due = self.max_steps
            self.ticks += due
            self._origin = now - self.ticks * self.dt     # the next tick is due one dt from now
            return due
        self.ticks += due
        return due

    def time_until_next(self) -> float:
        """Seconds until the next tick is due (0 if it already is; dt while paused)."""
        if self._paused:
            return self.dt
        wait = self._origin + (self.ticks + 1) * self.dt - self.clock()
        return wait if wait > 0.0 else 0.0

    @property
    def paused(self) -> bool:
        return self._paused

    def pause(self) -> None:
        self._paused = True

    def resume(self) -> None:
        if self._paused:
            self._paused = False
            self.restart()

    def restart(self) -> None:
        """Start the schedule afresh from now: time until now is neither caught up nor
        counted as dropped (after the first frame, which may wait for the JIT)."""
        self._origin = self.clock() - self.ticks * self.dt


class RateMeter:
    """Events per second over the last `window` seconds (frame rate, tick rate)."""

    def __init__(self, window: float = 1.0):
        self.window = window
        self._times: deque = deque()
        self._counts: deque = deque()
        self._total = 0

    def add(self, now: float, count: int = 1) -> None:
        self._times.append(now)
        self._counts.append(count)
        self._total += count
        while self._times and self._times[0] < now - self.window:
            self._times.popleft()
            self._total -= self._counts.popleft()

    def rate(self, now: float) -> float:
        while self._times and self._times[0] < now - self.window:
            self._times.popleft()
            self._total -= self._counts.popleft()
        if not self._times:
            return 0.0
        span = max(now - self._times[0], self.window * 0.5)
        return self._total / span


# -- the game in a window -------------------------------------------------------------------------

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


def warm_up_worlds(seed: int, endless: bool = False, renders: int = WARM_UP_RENDERS):
    """The scratch world the warm-up renders, at each of its `renders` frames: the game's start,
    flown WARM_UP_TICKS ticks with the laser firing between two frames (one World, stepped)."""
    scratch = World(seed, endless=endless)
    firing = TickInput(fire=True)
    for i in range(renders):
        for _ in range(WARM_UP_TICKS if i else 0):
            scratch.step(firing)
        yield scratch


class GameApp:
    """One game in a window: World + renderer + display + the fixed-step loop above.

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
        self.world = world
        self.display = display
        self.renderer = renderer
        self.recorder = recorder
        self.clock = clock
        self.sleep = sleep
        self.latch = InputLatch()
        self.scheduler = FixedStepScheduler(DT, max_catch_up, clock)
        self.best_score_path = best_score_path
        self._saved_best = world.best_score
        self._round_best_before = world.best_score
        self._replay_inputs = None if replay is None else iter(replay.inputs)
        self.replay_finished = False
        self.paused = False
        self.show_stats = False
        self.quit_requested = False
        self.frame = None
        self.frames_presented = 0
        self.lasers_fired = 0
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
        self.warm_up_renders = warm_up_renders     # see WARM_UP_RENDERS
        self.renders = (RenderThread(renderer, clock, kernel_threads) if render_thread
                        else InlineRenders(renderer, clock))
        self._unshown = None                       # a _FrameToShow waiting for the next loop
        self.exit_at_replay_end = exit_at_replay_end
        self._started = clock()

    # -- the display's sink: key actions and window events --

    def press(self, action: str) -> None:
        if action in GAME_ACTIONS:
            if self._replay_inputs is None:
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

    def _next_input(self) -> TickInput | None:
        if self._replay_inputs is None:
            return self.latch.next_tick_input()
        bits = next(self._replay_inputs, None)
        if bits is None:
            self.replay_finished = True
            return None
        return TickInput.from_bits(bits)

    def tick(self, steps: int) -> int:
        """Run up to `steps` simulation ticks; returns how many ran (fewer at a replay's end)."""
        world = self.world
        ran = 0
        for _ in range(steps):
            inp = self._next_input()
            if inp is None:
                break
            if self.recorder is not None:
                self.recorder.record(inp)
            world.step(inp)
            ran += 1
            events = world.events
            if events & EVENT_LASER_FIRED:
                self.lasers_fired += 1
            if world.best_score > self._saved_best:
                self._save_best(world.best_score)     # a round just ended with a new best
            if events & EVENT_ROUND_STARTED:
                self._round_best_before = world.best_score
        return ran

    def _save_best(self, score: int) -> None:
        self._saved_best = score
        if self.best_score_path is False:
            return
        from game.best_score import save_best_score
        save_best_score(score, self.best_score_path)

    # -- frames --

    def overlay_blocks(self) -> tuple:
        from game import overlay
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
            blocks.append(overlay.game_over_block(
                world.score, world.best_score,
                new_best=world.score > 0 and world.score > self._round_best_before,
                can_restart=self._replay_inputs is None))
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
        (see WARM_UP_RENDERS); the clock starts afterwards. The game's world is not touched.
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
        from game.overlay import loading_block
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
                block = loading_block(missing_at_start - len(jit.uncompiled()),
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


# -- the command line -----------------------------------------------------------------------------

def parse_size(text: str) -> tuple[int, int]:
    """'WxH' -> (W, H), for argparse."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 518x292, got {text!r}")
    w, h = int(parts[0]), int(parts[1])
    if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
        raise argparse.ArgumentTypeError(f"sizes must be between 1 and {MAX_SIZE}, got {text!r}")
    return w, h


def _non_negative_int(text: str) -> int:
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return value


def _seed(text: str) -> int:
    value = _non_negative_int(text)
    if value >= 2**64:
        raise argparse.ArgumentTypeError(f"a seed is below 2**64, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    value = _non_negative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError("expected a positive integer, got 0")
    return value


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m game",
        description="SpaceFlight: fly through an asteroid field. WASD or arrows move, SPACE "
                    "fires, R restarts after a game over, P pauses, F3 shows stats, F11 "
                    "toggles fullscreen, Esc quits.")
    p.add_argument("--seed", type=_seed, default=None,
                   help="world seed (default: random in a window, 0 with --headless)")
    p.add_argument("--endless", action="store_true",
                   help="play like the original: hits only flash the screen, no game over")
    p.add_argument("--display", choices=DISPLAY_KINDS, default="auto",
                   help="window backend: pyglet (OpenGL 3.3) or tk; auto tries pyglet first")
    p.add_argument("--internal-size", type=parse_size, default=DEFAULT_INTERNAL_SIZE,
                   metavar="WxH", help=f"render resolution (default "
                                       f"{DEFAULT_INTERNAL_SIZE[0]}x{DEFAULT_INTERNAL_SIZE[1]})")
    p.add_argument("--window-size", type=parse_size, default=DEFAULT_WINDOW_SIZE, metavar="WxH",
                   help=f"window size (default {DEFAULT_WINDOW_SIZE[0]}x{DEFAULT_WINDOW_SIZE[1]})")
    p.add_argument("--scale", choices=SCALE_MODES, default=DEFAULT_SCALE,
                   help="how the frame is scaled to the window (default %(default)s)")
    p.add_argument("--fullscreen", action="store_true", help="start in fullscreen")
    p.add_argument("--record", metavar="FILE", help="save the seed and every tick's input")
    p.add_argument("--replay", metavar="FILE", help="play a recorded game back")
    p.add_argument("--headless", action="store_true",
                   help="no window: the autopilot flies and the frames go to --out")
    p.add_argument("--frames", type=_positive_int, default=None,
                   help="headless: frames to render, 2 ticks (1/30 s) each (with --replay: "
                        "default the whole replay)")
    p.add_argument("--out", metavar="FILE",
                   help="headless: .png (last frame), .gif or .webp (30 fps animation), or a "
                        "folder (ending in / or existing) of numbered PNGs")
    p.add_argument("--ship-obj", metavar="FILE", help="fly your own ship: a Wavefront OBJ (+ MTL, textures)")
    p.add_argument("--asteroid-obj", metavar="FILE", help="an OBJ to use as the asteroids' base mesh")
    p.add_argument("--hologram-obj", metavar="FILE", help="an OBJ to show as the hologram")
    p.add_argument("--debug-view", choices=DEBUG_VIEW_CHOICES, default="final",
                   help="show an intermediate: the shadow map, the bright target, no bloom, normals, shadow factor")
    p.add_argument("--fxaa", choices=("quality", "console", "off"), default="quality",
                   help="anti-aliasing: Lottes' full FXAA (default), the console variant, or none")
    p.add_argument("--bloom-levels", type=int, choices=(0, 1, 2), default=0,
                   help="bloom at full (0, default), half (1) or quarter (2) resolution")
    p.add_argument("--no-shadows", action="store_true", help="skip the shadow pass")
    p.add_argument("--no-bloom", action="store_true", help="skip the bloom")
    p.add_argument("--frame-log", metavar="FILE.csv",
                   help="window: write how long each frame took (input, ticks, render, present) to "
                        "a CSV file, and print at exit where the frames and missed ticks went")
    p.add_argument("--render-threads", type=_positive_int, default=None, metavar="N",
                   help="window: threads for the render's kernels (default: every core but one, "
                        "which is left to the display; the frames are the same whatever N)")
    p.add_argument("--exit-at-end", action="store_true",
                   help="with --replay in a window: quit when the replay ends (to measure a run "
                        "with --frame-log; python -m bench --window does)")
    p.add_argument("--debug-state-file", metavar="PATH", help=argparse.SUPPRESS)
    return p


def _check_args(parser, args) -> None:
    if args.internal_size[0] < MIN_INTERNAL_SIZE or args.internal_size[1] < MIN_INTERNAL_SIZE:
        parser.error(f"--internal-size must be at least {MIN_INTERNAL_SIZE}x{MIN_INTERNAL_SIZE}")
    if args.record and args.replay:
        parser.error("--record and --replay cannot be used together")
    if args.replay and (args.seed is not None or args.endless):
        parser.error("--seed and --endless come from the replay; do not give them with --replay")
    if args.headless:
        if not args.out:
            parser.error("--headless needs --out FILE")
        if args.frames is None and not args.replay:
            parser.error("--headless needs --frames N (or --replay FILE)")
    elif args.frames is not None or args.out:
        parser.error("--frames and --out are for --headless flights")
    if args.headless and args.frame_log:
        parser.error("--frame-log is for the window (a headless flight is not paced)")
    if args.exit_at_end and (not args.replay or args.headless):
        parser.error("--exit-at-end is for a --replay in a window (a headless flight ends anyway)")
    if args.headless and args.render_threads is not None:
        parser.error("--render-threads is for the window (a headless flight uses every core; "
                     "set NUMBA_NUM_THREADS to change that)")


def main(argv=None, *, renderer_factory=None) -> int:
    """Run the program; returns the exit status. renderer_factory(width, height, profiler)
    replaces game.render.GameRenderer (tests use it to plug in a cheap renderer)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    _check_args(parser, args)
    from game import user_warnings
    user_warnings.install()
    try:
        if args.headless:
            from game.headless import run_headless
            return run_headless(args, renderer_factory=renderer_factory)
        return run_window(args, renderer_factory=renderer_factory)
    except KeyboardInterrupt:
        return 130
    except ModelFileError as e:
        print(f"spaceflight: {e}", file=sys.stderr)
        return 2


# game.render.DEBUG_VIEWS, repeated so that parsing arguments does not load the renderer (a test
# keeps the two equal).
DEBUG_VIEW_CHOICES = ("final", "shadow_map", "bright", "no_bloom", "normals", "shadow_factor")


class ModelFileError(ValueError):
    """A --ship-obj / --asteroid-obj / --hologram-obj file that cannot be used."""


def render_options(args) -> dict:
    """GameRenderer keyword arguments for the quality and model flags that differ from the defaults.

    The OBJ files are loaded here once, so that a broken file is reported in one line up front."""
    opts: dict = {}
    models = {k: getattr(args, k) for k in ("ship_obj", "asteroid_obj", "hologram_obj")
              if getattr(args, k, None)}
    if models:
        from softgfx.obj import ObjWarning, load_obj
        for flag, path in models.items():
            try:
                with warnings.catch_warnings():   # the renderer's own load shows them, once
                    warnings.simplefilter("ignore", ObjWarning)
                    load_obj(path)
            except (OSError, ValueError) as e:
                raise ModelFileError(f"--{flag.replace('_', '-')} {path}: {e}") from None
        opts["models"] = models
    if getattr(args, "debug_view", "final") != "final":
        opts["debug_view"] = args.debug_view
    if getattr(args, "fxaa", "quality") != "quality":
        opts["fxaa"] = args.fxaa
    if getattr(args, "bloom_levels", 0):
        opts["bloom_levels"] = args.bloom_levels
    if getattr(args, "no_shadows", False):
        opts["shadows"] = False
    if getattr(args, "no_bloom", False):
        opts["bloom"] = False
    return opts


def make_renderer(width: int, height: int, factory=None, options: dict | None = None):
    """The game renderer at width x height, with a profiler (for the F3 overlay). On a first run
    (kernels missing from numba's cache) the compile helper starts here (game.kernel_signatures)."""
    from softgfx.profiler import Profiler
    profiler = Profiler(enabled=True, keep_frames=1)
    if factory is None:
        from game.kernel_signatures import start_compile_helper
        start_compile_helper()   # a first run: a second process compiles beside this one
        from game.render import GameRenderer
        factory = GameRenderer
    return factory(width, height, profiler=profiler, **(options or {}))


@contextlib.contextmanager
def on_interrupt(callback):
    """Ctrl+C in the terminal calls `callback` (the game quits as with Esc, a flight stops after
    the frame it is on) instead of raising KeyboardInterrupt, which inside a kernel call would end
    in a wall of numba errors. A second Ctrl+C interrupts at once, as usual."""
    def handler(signum, frame):
        signal.signal(signal.SIGINT, signal.default_int_handler)
        callback()

    try:
        before = signal.signal(signal.SIGINT, handler)
    except ValueError:                    # not the main thread: leave Ctrl+C alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)


def run_window(args, *, renderer_factory=None) -> int:
    """The interactive game (see the module docstring)."""
    import numpy as np

    from game.best_score import load_best_score
    from game.display import (
        NoDisplayError, DisplayUnavailable, display_server_available, open_display,
    )
    from game.overlay import loading_block

    replay = None
    if args.replay:
        from game.replay import ReplayError, load_replay
        try:
            replay = load_replay(args.replay)
        except ReplayError as e:
            say(f"error: {e}")
            return EXIT_USAGE
    from game.render_thread import available_kernel_threads, window_kernel_threads
    kernel_threads = args.render_threads or window_kernel_threads()
    if kernel_threads > available_kernel_threads():
        say(f"error: --render-threads {kernel_threads}: numba has {available_kernel_threads()} "
            f"thread(s) here (NUMBA_NUM_THREADS)")
        return EXIT_USAGE
    if not display_server_available():
        say(f"no display (DISPLAY and WAYLAND_DISPLAY are unset); to fly without a window, "
            f"run: {HEADLESS_COMMAND}")
        return EXIT_USAGE
    try:
        display = open_display(args.display, window_size=args.window_size,
                               frame_size=args.internal_size, scale=args.scale,
                               fullscreen=args.fullscreen, notice=say)
    except NoDisplayError as e:
        say(f"no display could be opened ({e}); to fly without a window, run: "
            f"{HEADLESS_COMMAND}")
        return EXIT_USAGE
    except DisplayUnavailable as e:
        say(f"cannot open a {args.display} window ({e}); try another --display, or fly "
            f"without a window: {HEADLESS_COMMAND}")
        return EXIT_USAGE

    recorder = None
    log_file = None
    try:
        width, height = args.internal_size
        display.present(np.zeros((height, width, 3), np.uint8), (loading_block(),))
        if replay is not None:
            world = World(replay.seed, endless=replay.endless)
        else:
            seed = args.seed if args.seed is not None else secrets.randbits(32)
            world = World(seed, endless=args.endless, best_score=load_best_score())
            if args.record:
                from game.replay import ReplayWriter
                try:
                    recorder = ReplayWriter(args.record, seed, args.endless)
                except OSError as e:
                    say(f"error: cannot write the replay {args.record!r}: {e.strerror or e}")
                    return EXIT_USAGE
        frame_log = None
        if args.frame_log:
            try:
                log_file = open(args.frame_log, "w", newline="")   # rows are written as frames come
            except OSError as e:
                say(f"error: cannot write the frame log {args.frame_log!r}: {e.strerror or e}")
                return EXIT_USAGE
            frame_log = FrameLog(DT, keep=0, stream=log_file)
        renderer = make_renderer(width, height, renderer_factory, render_options(args))
        app = GameApp(world, display, renderer, replay=replay, recorder=recorder,
                      best_score_path=False if replay is not None else None,
                      debug_state_path=args.debug_state_file, frame_log=frame_log,
                      warm_up_renders=WARM_UP_RENDERS, render_thread=True,
                      kernel_threads=kernel_threads, exit_at_replay_end=args.exit_at_end)
        try:
            with on_interrupt(app.request_close):
                return app.run()
        finally:
            if frame_log is not None:
                frame_log.flush()
                say(frame_log.summary_line())
    finally:
        if recorder is not None:
            recorder.close()
        if log_file is not None:
            log_file.close()
        display.close()
