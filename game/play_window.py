"""`python -m game` in a window: open the display, set the game up, run GameApp until it ends.

Everything the user got wrong (an unusable replay, record or frame-log file, too many render
threads, no display) is one line on stderr and exit status 2, as game.cli promises.
"""

from __future__ import annotations

import os
import secrets

import numpy as np

from game import display as displays
from game.best_score import load_best_score
from game.frame_log import FrameLog
from game.overlay import loading_block
from game.render_thread import available_kernel_threads, window_kernel_threads
from game.renderer_setup import make_renderer, render_options
from game.replay import ReplayError, ReplayWriter, load_replay
from game.sim import DT, World
from game.terminal import EXIT_USAGE, on_interrupt, say
from game.warm_up import WARM_UP_RENDERS
from game.window_loop import GameApp

# How to fly without a window, in the words the user started us with (run.py says how it did).
HEADLESS_COMMAND = (os.environ.get("SPACEFLIGHT_LAUNCHER", "python -m game")
                    + " --headless --frames 600 --out flight.gif")


def run_window(args, *, renderer_factory=None) -> int:
    """The interactive game (see game.window_loop); the exit status."""
    replay = None
    if args.replay:
        try:
            replay = load_replay(args.replay)
        except ReplayError as e:
            say(f"error: {e}")
            return EXIT_USAGE
    kernel_threads = args.render_threads or window_kernel_threads()
    if kernel_threads > available_kernel_threads():
        say(f"error: --render-threads {kernel_threads}: numba has {available_kernel_threads()} "
            f"thread(s) here (NUMBA_NUM_THREADS)")
        return EXIT_USAGE
    if not displays.display_server_available():
        say(f"no display (DISPLAY and WAYLAND_DISPLAY are unset); to fly without a window, "
            f"run: {HEADLESS_COMMAND}")
        return EXIT_USAGE
    try:
        display = displays.open_display(args.display, window_size=args.window_size,
                                        frame_size=args.internal_size, scale=args.scale,
                                        fullscreen=args.fullscreen, notice=say)
    except displays.NoDisplayError as e:
        say(f"no display could be opened ({e}); to fly without a window, run: "
            f"{HEADLESS_COMMAND}")
        return EXIT_USAGE
    except displays.DisplayUnavailable as e:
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
