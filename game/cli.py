"""SpaceFlight's command line, `python -m game`: the options, their checks, and what runs.

Without --headless the game plays in a window (game.play_window, game.window_loop); with it the
autopilot or a replay flies without one and the frames go to files (game.headless).

Exit status: 0 normally (Ctrl+C in the terminal quits the window like Esc); 2 for bad arguments,
an unusable replay or output file, or no display (one line on stderr, no traceback); 130 for a
headless flight stopped with Ctrl+C; 1 for anything unexpected.
"""

from __future__ import annotations

import argparse
import sys

from game import user_warnings
from game.display import DISPLAY_KINDS, SCALE_MODES
from game.headless import run_headless
from game.play_window import run_window
from game.renderer_setup import ModelFileError
from game.settings import (
    BLOOM_LEVELS, DEBUG_VIEWS, DEFAULT_INTERNAL_SIZE, DEFAULT_SCALE, DEFAULT_WINDOW_SIZE,
    FXAA_MODES, MAX_SIZE, MIN_INTERNAL_SIZE,
)
from game.terminal import EXIT_INTERRUPTED, EXIT_USAGE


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
    p.add_argument("--debug-view", choices=DEBUG_VIEWS, default=DEBUG_VIEWS[0],
                   help="show an intermediate: the shadow map, the bright target, no bloom, normals, shadow factor")
    p.add_argument("--fxaa", choices=FXAA_MODES, default=FXAA_MODES[0],
                   help="anti-aliasing: Lottes' full FXAA (default), the console variant, or none")
    p.add_argument("--bloom-levels", type=int, choices=BLOOM_LEVELS, default=BLOOM_LEVELS[0],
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


def check_args(parser, args) -> None:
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
    check_args(parser, args)
    user_warnings.install()
    try:
        if args.headless:
            return run_headless(args, renderer_factory=renderer_factory)
        return run_window(args, renderer_factory=renderer_factory)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except ModelFileError as e:
        print(f"spaceflight: {e}", file=sys.stderr)
        return EXIT_USAGE
