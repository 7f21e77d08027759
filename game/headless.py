"""Headless flights: the autopilot (or a replay) flies, every frame is rendered, frames go to files.

    python -m game --headless --frames 600 --out flight.gif

Time: one headless frame is TICKS_PER_FRAME = 2 simulation ticks, i.e. 1/30 s of game time,
for every kind of output; frame k (k = 1..N) shows the world after 2k ticks, so N frames are
N/30 s of play and a recording of them holds 2N ticks.

Outputs, chosen by --out:
  *.png                       the last frame;
  *.gif, *.webp               every frame, an animation at ANIMATION_FPS = 30 fps (GIF stores
                              delays in 1/100 s, so its frames last 30, 30 and 40 ms in turn);
  a folder (ending in "/" or  every frame as frame_00001.png, frame_00002.png, ...
  an existing directory)
The frames show what the window shows, game-over screen included (not the F3 stats): each is a
step of a game.session.Session, as each of the window's frames is.

The pilot is game.sim.Autopilot(seed) with HEADLESS_LAPSE_RATE attention lapses per second, so
flights show hits, game overs and restarts too. --record saves the seed and the input of every
tick; --replay plays such a file back instead of the pilot, to the identical frames (so the
output files are byte-identical); its frame count defaults to the whole replay.

Errors that are the user's (an unusable replay, an unsupported or unwritable output, more
frames than the replay holds) are one line on stderr and exit status 2. Ctrl+C stops the flight
after the frame it is on: the output is written with the frames so far, and the exit status is 130.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from game.renderer_setup import make_renderer, render_options
from game.replay import ReplayError, ReplayWriter, load_replay
from game.session import Session, replay_input
from game.settings import TICKS_PER_FRAME
from game.sim import Autopilot, World
from game.terminal import EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, on_interrupt, say

ANIMATION_FPS = 30
GIF_DELAYS_MS = (30, 30, 40)          # averages 1000/30 ms in GIF's 10 ms units
WEBP_DELAYS_MS = (33, 33, 34)
HEADLESS_LAPSE_RATE = 0.1             # autopilot lapses per second ...
HEADLESS_LAPSE_DURATION = 2.0         # ... each this many seconds long
DEFAULT_HEADLESS_SEED = 0
PROGRESS_INTERVAL = 0.25              # s between two progress-bar updates


class HeadlessError(Exception):
    """A problem with the user's request or files; the message is one line."""


def output_kind(path: str) -> str:
    """'png', 'gif', 'webp' or 'dir' for an --out path; HeadlessError for anything else."""
    text = os.fspath(path)
    if text.endswith(("/", os.sep)) or os.path.isdir(text):
        return "dir"
    ext = os.path.splitext(text)[1].lower()
    if ext in (".png", ".gif", ".webp"):
        return ext[1:]
    raise HeadlessError(f"--out {text!r}: use a .png, .gif or .webp file, or a folder "
                        f"(ending in '/') for numbered PNGs")


def frame_file_name(index: int, total: int) -> str:
    """Name of frame `index` (1-based) in a folder of `total` frames: frame_00001.png, ..."""
    return f"frame_{index:0{max(5, len(str(total)))}d}.png"


# -- writers: one per kind of output; add(frame) per frame, then finish() --

class LastFrameWriter:
    """*.png: keeps the last frame and saves it at the end."""

    def __init__(self, path: str):
        self.path = path
        self._last = None

    def add(self, frame: np.ndarray) -> None:
        self._last = frame

    def finish(self) -> None:
        from PIL import Image
        if self._last is not None:
            Image.fromarray(self._last, "RGB").save(self.path, format="PNG")


class AnimationWriter:
    """*.gif or *.webp: collects the frames (GIF frames quantised on arrival, to keep memory
    down) and writes the animation at the end."""

    def __init__(self, path: str, kind: str):
        self.path = path
        self.kind = kind
        self._images = []

    def add(self, frame: np.ndarray) -> None:
        from PIL import Image
        image = Image.fromarray(frame, "RGB")
        if self.kind == "gif":
            # fast octree: 1 ms a frame at 518x292 where median cut takes 16 ms
            image = image.quantize(256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
        else:
            image = image.copy()
        self._images.append(image)

    def finish(self) -> None:
        if not self._images:
            return
        first, rest = self._images[0], self._images[1:]
        delays = GIF_DELAYS_MS if self.kind == "gif" else WEBP_DELAYS_MS
        durations = [delays[i % len(delays)] for i in range(len(self._images))]
        if self.kind == "gif":
            first.save(self.path, format="GIF", save_all=True, append_images=rest,
                       duration=durations, loop=0, optimize=False)
        else:
            first.save(self.path, format="WEBP", save_all=True, append_images=rest,
                       duration=durations, loop=0, quality=85, method=4)


class FolderWriter:
    """A folder: writes every frame as a numbered PNG as soon as it is rendered."""

    def __init__(self, path: str, total: int):
        self.path = path
        self.total = total
        self.count = 0

    def add(self, frame: np.ndarray) -> None:
        from PIL import Image
        self.count += 1
        Image.fromarray(frame, "RGB").save(
            os.path.join(self.path, frame_file_name(self.count, self.total)), format="PNG")

    def finish(self) -> None:
        pass


def make_writer(path: str, total: int):
    kind = output_kind(path)
    if kind == "dir":
        try:
            os.makedirs(path, exist_ok=True)
        except OSError as e:
            raise HeadlessError(f"--out {path!r}: cannot create the folder: "
                                f"{e.strerror or e}") from None
        return FolderWriter(path, total)
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise HeadlessError(f"--out {path!r}: the folder {parent!r} does not exist")
    return LastFrameWriter(path) if kind == "png" else AnimationWriter(path, kind)


# -- progress -------------------------------------------------------------------------------------

class ProgressBar:
    """A one-line progress bar on a stream: frames done, frame rate, time left (\\r updates).

    The rate and the time left count from the first update on: the frames before it carry the
    start-up (on a first run, the kernels' compile), which says nothing of the frames to come.
    Until a second update there is no rate yet."""

    WIDTH = 24

    def __init__(self, total: int, stream=None, clock=time.perf_counter):
        self.total = total
        self.stream = sys.stderr if stream is None else stream
        self.clock = clock
        self.start = clock()
        self._next = self.start
        self._shown = False
        self._since = None   # (frames done, time) at the first update

    def line(self, done: int, now: float) -> str:
        rate = None
        if self._since is not None and done > self._since[0] and now > self._since[1]:
            rate = (done - self._since[0]) / (now - self._since[1])
        filled = self.WIDTH * done // self.total if self.total else self.WIDTH
        bar = "#" * filled + "-" * (self.WIDTH - filled)
        if rate is None:
            return f"\rframe {done}/{self.total} [{bar}]   --- fps  ETA -:-- "
        minutes, seconds = divmod(int((self.total - done) / rate + 0.5), 60)
        return (f"\rframe {done}/{self.total} [{bar}] {rate:5.1f} fps  "
                f"ETA {minutes}:{seconds:02d} ")

    def update(self, done: int) -> None:
        now = self.clock()
        if self._since is None:
            self._since = (done, now)
        if now >= self._next or done == self.total:
            self.stream.write(self.line(done, now))
            self.stream.flush()
            self._next = now + PROGRESS_INTERVAL
            self._shown = True

    def finish(self) -> None:
        if self._shown:
            self.stream.write("\n")
            self.stream.flush()


# -- the flight -----------------------------------------------------------------------------------

def fly(world, frames: int, renderer, *, pilot=None, inputs=None, recorder=None):
    """Yield `frames` rendered frames, TICKS_PER_FRAME ticks apart, with the game-over screen
    drawn in: the steps of one game.session.Session. The keys come from `pilot` (an Autopilot)
    or from `inputs` (replay bytes; the last frame gets fewer ticks if they run out). `recorder`
    records every tick's input."""
    if (pilot is None) == (inputs is None):
        raise ValueError("give exactly one of pilot and inputs")
    next_input = pilot.decide if pilot is not None else replay_input(inputs)
    session = Session(world, renderer, next_input, recorder=recorder)
    for _ in range(frames):
        yield session.draw_game_over(session.step(TICKS_PER_FRAME))


def run_headless(args, *, renderer_factory=None, stream=None) -> int:
    """`--headless`: fly, render and write --out (see the module docstring); the exit status."""
    try:
        return _run(args, renderer_factory, sys.stderr if stream is None else stream)
    except HeadlessError as e:
        say(f"error: {e}")
        return EXIT_USAGE


def _run(args, renderer_factory, stream) -> int:
    replay = None
    if args.replay:
        try:
            replay = load_replay(args.replay)
        except ReplayError as e:
            raise HeadlessError(str(e)) from None
        replay_frames = -(-replay.tick_count // TICKS_PER_FRAME)
        frames = args.frames if args.frames is not None else replay_frames
        if frames > replay_frames:
            raise HeadlessError(f"--frames {frames}: the replay holds {replay.tick_count} ticks, "
                                f"only {replay_frames} frames of {TICKS_PER_FRAME} ticks")
        if frames == 0:
            raise HeadlessError(f"replay {args.replay!r} holds no ticks")
        world = World(replay.seed, endless=replay.endless)
        pilot = None
    else:
        frames = args.frames
        seed = args.seed if args.seed is not None else DEFAULT_HEADLESS_SEED
        world = World(seed, endless=args.endless)
        pilot = Autopilot(seed, lapse_rate=HEADLESS_LAPSE_RATE,
                          lapse_duration=HEADLESS_LAPSE_DURATION)
    writer = make_writer(args.out, frames)

    recorder = None
    if args.record:
        try:
            recorder = ReplayWriter(args.record, world.seed, world.endless)
        except OSError as e:
            raise HeadlessError(f"cannot write the replay {args.record!r}: "
                                f"{e.strerror or e}") from None
    width, height = args.internal_size
    try:
        renderer = make_renderer(width, height, renderer_factory, render_options(args))
        progress = ProgressBar(frames, stream)
        flight = fly(world, frames, renderer, pilot=pilot,
                     inputs=None if replay is None else replay.inputs, recorder=recorder)
        stop = []
        done = 0
        try:
            with on_interrupt(lambda: stop.append(True)):
                for done, frame in enumerate(flight, start=1):
                    writer.add(frame)
                    progress.update(done)
                    if stop:
                        break
            progress.finish()
            writer.finish()
        except OSError as e:
            raise HeadlessError(f"cannot write {args.out!r}: {e.strerror or e}") from None
    finally:
        if recorder is not None:
            recorder.close()
    if stop:
        print(f"interrupted after {done} of {frames} frames; {args.out} has what was rendered", file=stream)
        return EXIT_INTERRUPTED
    return EXIT_OK
