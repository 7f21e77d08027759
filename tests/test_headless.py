"""Headless flights and their output files; record -> replay; the no-display message; bad arguments.

Most flights use a cheap test double renderer in-process (game.cli.main's renderer_factory);
one record -> replay round trip runs `python -m game` with the real renderer at a tiny size.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from game.cli import main
from game.headless import (
    HEADLESS_LAPSE_DURATION, HEADLESS_LAPSE_RATE, TICKS_PER_FRAME, HeadlessError, ProgressBar,
    fly, frame_file_name, output_kind,
)
from game.replay import load_replay
from game.sim import NO_INPUT, Autopilot, World
from game.sim.constants import SHIP_HIT_OFFSET_Y, SHIP_HIT_OFFSET_Z

ROOT = Path(__file__).resolve().parent.parent
SIZE = ("--internal-size", "64x36")


class DotRenderer:
    """Test double: ship, asteroids and lasers as coloured squares on black (reads the world)."""

    def __init__(self, width, height, profiler=None):
        self.width, self.height, self.profiler = width, height, profiler

    def _dot(self, img, x, y, colour, r=2):
        px = int((x + 10) / 20 * (self.width - 1))
        py = int((6 - y) / 12 * (self.height - 1))
        img[max(0, py - r):max(0, py + r + 1), max(0, px - r):max(0, px + r + 1)] = colour

    def render(self, world) -> np.ndarray:
        img = np.zeros((self.height, self.width, 3), np.uint8)
        for i in np.flatnonzero(world.ast_active):
            self._dot(img, world.ast_pos[i, 0], world.ast_pos[i, 1], (120, 120, 120), 3)
        for i in np.flatnonzero(world.las_active):
            self._dot(img, world.las_pos[i, 0], world.las_pos[i, 1], (255, 0, 0), 0)
        self._dot(img, world.ship_pos[0], world.ship_pos[1], (255, 255, 255))
        img[0, :world.tick % self.width] = (0, 255, 0)      # the clock, so frames differ
        return img


def run(argv, capsys=None) -> int:
    return main([str(a) for a in argv], renderer_factory=DotRenderer)


def run_module(args, env=None, timeout=300):
    full_env = dict(os.environ)
    full_env["PYTHONPATH"] = str(ROOT) + os.pathsep + full_env.get("PYTHONPATH", "")
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", "game", *map(str, args)], capture_output=True,
                          text=True, env=full_env, cwd=ROOT, timeout=timeout)


def expected_frame(seed: int, frames: int) -> np.ndarray:
    """The last headless frame, computed independently: World + Autopilot, 2 ticks a frame."""
    world = World(seed)
    pilot = Autopilot(seed, lapse_rate=HEADLESS_LAPSE_RATE, lapse_duration=HEADLESS_LAPSE_DURATION)
    for _ in range(frames * TICKS_PER_FRAME):
        world.step(pilot.decide(world))
    assert not world.game_over                   # (no game-over text to draw in)
    return DotRenderer(64, 36).render(world)


# -- output files ---------------------------------------------------------------------------------

def test_png_is_the_last_frame(tmp_path):
    out = tmp_path / "last.png"
    assert run(["--headless", "--frames", 45, "--out", out, "--seed", 3, *SIZE]) == 0
    image = Image.open(out)
    assert image.format == "PNG" and image.mode == "RGB" and image.size == (64, 36)
    assert np.array_equal(np.asarray(image), expected_frame(3, 45))


def test_default_seed_is_zero(tmp_path):
    out = tmp_path / "last.png"
    assert run(["--headless", "--frames", 10, "--out", out, *SIZE]) == 0
    assert np.array_equal(np.asarray(Image.open(out)), expected_frame(0, 10))


def test_gif_has_every_frame_at_30fps(tmp_path):
    out = tmp_path / "flight.gif"
    assert run(["--headless", "--frames", 12, "--out", out, "--seed", 1, *SIZE]) == 0
    image = Image.open(out)
    assert image.format == "GIF" and image.size == (64, 36) and image.n_frames == 12
    durations = []
    for i in range(image.n_frames):
        image.seek(i)
        durations.append(image.info["duration"])
    assert sum(durations) / len(durations) == pytest.approx(1000 / 30, abs=0.5)
    image.seek(11)                                # frames differ (the clock bar grows)
    last = np.asarray(image.convert("RGB"))
    assert np.array_equal(last, expected_frame(1, 12))


def test_webp_has_every_frame(tmp_path):
    out = tmp_path / "flight.webp"
    assert run(["--headless", "--frames", 9, "--out", out, *SIZE]) == 0
    image = Image.open(out)
    assert image.format == "WEBP" and image.size == (64, 36) and image.n_frames == 9


@pytest.mark.parametrize("existing", [False, True])
def test_folder_of_numbered_pngs(tmp_path, existing):
    folder = tmp_path / "frames"
    if existing:
        folder.mkdir()
        arg = str(folder)                         # an existing directory, no trailing slash
    else:
        arg = str(folder) + "/"
    assert run(["--headless", "--frames", 7, "--out", arg, "--seed", 2, *SIZE]) == 0
    names = sorted(os.listdir(folder))
    assert names == [frame_file_name(i, 7) for i in range(1, 8)]
    assert names[0] == "frame_00001.png"
    last = np.asarray(Image.open(folder / names[-1]))
    assert last.shape == (36, 64, 3)
    assert np.array_equal(last, expected_frame(2, 7))


def test_output_kind():
    assert output_kind("a.PNG") == "png"
    assert output_kind("x/y.gif") == "gif"
    assert output_kind("y.webp") == "webp"
    assert output_kind("frames/") == "dir"
    with pytest.raises(HeadlessError):
        output_kind("a.jpg")
    with pytest.raises(HeadlessError):
        output_kind("noext")


def test_game_over_screen_is_drawn_into_headless_frames():
    world = World(9)
    for _ in range(3):                            # three forced hits end the game
        world.ast_active[0] = True
        world.ast_alpha[0] = 1.0
        world.ast_pos[0] = (world.ship_pos[0], world.ship_pos[1] + SHIP_HIT_OFFSET_Y, SHIP_HIT_OFFSET_Z)
        world.step(NO_INPUT)
    assert world.game_over
    renderer = DotRenderer(160, 90)
    frame = next(fly(world, 1, renderer, inputs=bytes(2)))
    plain = renderer.render(world)
    assert frame.shape == plain.shape
    changed = (frame != plain).any(axis=2)
    assert changed.sum() > 150                    # the text of the game-over screen ...
    rows = np.flatnonzero(changed.any(axis=1))
    assert 20 < rows.min() and rows.max() < 70    # ... in the middle of the picture


def test_progress_bar_line():
    clock = iter([10.0, 130.0, 130.5, 131.0, 132.0]).__next__
    stream = io.StringIO()
    bar = ProgressBar(20, stream, clock)
    bar.update(1)       # at 130 s: the first frame took 2 minutes (a compile): no rate from it
    bar.update(6)       # at 130.5 s: 5 frames in 0.5 s since, 10 fps, 14 left: 1.4 s
    bar.update(20)
    bar.finish()
    lines = stream.getvalue().split("\r")[1:]
    assert lines[0].startswith("frame 1/20 [#-----------------------]   --- fps  ETA -:--")
    assert lines[1].startswith("frame 6/20 [#######-----------------]  10.0 fps  ETA 0:01")
    assert lines[-1].startswith("frame 20/20 [########################]") and lines[-1].endswith("\n")


# -- record and replay ----------------------------------------------------------------------------

def test_record_then_replay_gives_identical_files(tmp_path):
    rec = tmp_path / "flight.sfr"
    a, b = tmp_path / "a.gif", tmp_path / "b.gif"
    assert run(["--headless", "--frames", 40, "--seed", 5, "--record", rec, "--out", a, *SIZE]) == 0
    replay = load_replay(rec)
    assert replay.seed == 5 and not replay.endless and replay.tick_count == 40 * TICKS_PER_FRAME
    assert run(["--headless", "--replay", rec, "--out", b, *SIZE]) == 0   # frames: the whole replay
    assert a.read_bytes() == b.read_bytes()
    assert Image.open(b).n_frames == 40


def test_endless_flag_is_recorded_and_replayed(tmp_path):
    rec = tmp_path / "e.sfr"
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert run(["--headless", "--frames", 30, "--endless", "--record", rec, "--out", a, *SIZE]) == 0
    assert load_replay(rec).endless
    assert run(["--headless", "--replay", rec, "--frames", 30, "--out", b, *SIZE]) == 0
    assert a.read_bytes() == b.read_bytes()


def test_replay_prefix_and_too_many_frames(tmp_path, capsys):
    rec = tmp_path / "r.sfr"
    assert run(["--headless", "--frames", 10, "--seed", 4, "--record", rec,
                "--out", tmp_path / "a.png", *SIZE]) == 0
    assert run(["--headless", "--replay", rec, "--frames", 6, "--out", tmp_path / "b.png",
                *SIZE]) == 0
    assert np.array_equal(np.asarray(Image.open(tmp_path / "b.png")), expected_frame(4, 6))
    capsys.readouterr()
    assert run(["--headless", "--replay", rec, "--frames", 11, "--out", tmp_path / "c.png",
                *SIZE]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds 20 ticks" in err[0]
    assert not (tmp_path / "c.png").exists()


def test_replay_with_an_odd_tick_count_ends_with_a_short_frame(tmp_path):
    from game.replay import ReplayWriter
    from game.sim import TickInput
    rec = tmp_path / "odd.sfr"
    with ReplayWriter(rec, 6) as writer:
        for bits in (8, 8, 8, 8, 24):             # right x4, then right + fire: 5 ticks
            writer.record(TickInput.from_bits(bits))
    out = tmp_path / "odd.gif"
    assert run(["--headless", "--replay", rec, "--out", out, *SIZE]) == 0
    assert Image.open(out).n_frames == 3          # 2 + 2 + 1 ticks


@pytest.mark.parametrize("damage, words", [
    (lambda data: data[:-5], "truncated"),
    (lambda data: data[:20] + bytes([data[20] ^ 1]) + data[21:], "corrupt or was edited"),
    (lambda data: b"NOTAREPLAY" + data[10:], "not a SpaceFlight replay"),
])
def test_damaged_replay_is_one_line_and_exit_2(tmp_path, capsys, damage, words):
    rec = tmp_path / "r.sfr"
    assert run(["--headless", "--frames", 10, "--record", rec, "--out", tmp_path / "a.png",
                *SIZE]) == 0
    rec.write_bytes(damage(rec.read_bytes()))
    capsys.readouterr()
    assert run(["--headless", "--replay", rec, "--out", tmp_path / "b.png", *SIZE]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and str(rec) in err[0]


def test_damaged_replay_from_the_command_line_has_no_traceback(tmp_path):
    rec = tmp_path / "cut.sfr"
    rec.write_bytes(b"SFREPLAY\x01\x00")
    proc = run_module(["--headless", "--replay", rec, "--out", tmp_path / "b.png"])
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "truncated" in lines[0] and "Traceback" not in proc.stderr
    # the same replay in a window is refused before any window opens
    proc = run_module(["--replay", rec], env={"DISPLAY": ""})
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_real_renderer_record_then_replay_identical_png(tmp_path):
    import game.render  # noqa: F401          (an import error fails the test: never a skip)
    rec, a, b = tmp_path / "r.sfr", tmp_path / "a.png", tmp_path / "b.png"
    size = ("--internal-size", "48x27")
    proc = run_module(["--headless", "--frames", 3, "--seed", 8, "--record", rec, "--out", a,
                       *size])
    assert proc.returncode == 0, proc.stderr[-2000:]
    proc = run_module(["--headless", "--replay", rec, "--out", b, *size])
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert a.read_bytes() == b.read_bytes()
    image = np.asarray(Image.open(a))
    assert image.shape == (27, 48, 3) and image.std() > 1.0     # a real picture, not blank


# -- no display, bad arguments --------------------------------------------------------------------

def test_no_display_is_one_line_and_exit_2():
    env = {k: "" for k in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = run_module([], env=env, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "no display" in lines[0] and "--headless --frames" in lines[0]
    assert proc.stdout == ""


def test_display_that_cannot_be_opened_is_one_line_and_exit_2():
    proc = run_module([], env={"DISPLAY": ":250", "WAYLAND_DISPLAY": ""}, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "no display could be opened" in lines[0] and "pyglet" in lines[0] and "tk" in lines[0]
    assert "--headless" in lines[0] and "Traceback" not in proc.stderr


@pytest.mark.parametrize("argv, words", [
    (["--frames", "10"], "for --headless"),
    (["--out", "x.png"], "for --headless"),
    (["--headless", "--frames", "10"], "needs --out"),
    (["--headless", "--out", "x.png"], "needs --frames"),
    (["--headless", "--frames", "0", "--out", "x.png"], "positive"),
    (["--seed", "-3"], "non-negative"),
    (["--internal-size", "640"], "WIDTHxHEIGHT"),
    (["--internal-size", "8x8"], "at least"),
    (["--display", "vulkan"], "invalid choice"),
    (["--scale", "cubic"], "invalid choice"),
    (["--record", "a", "--replay", "b"], "cannot be used together"),
    (["--replay", "b", "--seed", "3"], "come from the replay"),
])
def test_bad_arguments_exit_2(argv, words, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert words in capsys.readouterr().err


def test_unusable_output_is_one_line_and_exit_2(tmp_path, capsys):
    assert run(["--headless", "--frames", 2, "--out", tmp_path / "a.jpg", *SIZE]) == 2
    assert "use a .png, .gif or .webp" in capsys.readouterr().err
    assert run(["--headless", "--frames", 2, "--out", tmp_path / "no" / "a.png", *SIZE]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not exist" in err[0]


# -- Ctrl+C ---------------------------------------------------------------------------------------

class InterruptingRenderer(DotRenderer):
    """Presses Ctrl+C (SIGINT to this process) while rendering frame `at`."""

    at = 3

    def __init__(self, width, height, profiler=None):
        super().__init__(width, height, profiler)
        self.calls = 0

    def render(self, world):
        self.calls += 1
        if self.calls == self.at:
            import signal
            os.kill(os.getpid(), signal.SIGINT)
        return super().render(world)


def test_ctrl_c_stops_the_flight_after_the_frame_and_keeps_it(tmp_path, capsys):
    out = tmp_path / "f.gif"
    status = main([*SIZE, "--headless", "--frames", "50", "--out", str(out)],
                  renderer_factory=InterruptingRenderer)
    assert status == 130
    assert "interrupted after 3 of 50 frames" in capsys.readouterr().err
    with Image.open(out) as im:
        assert im.n_frames == 3


def test_a_second_ctrl_c_interrupts_at_once():
    import signal
    from game.terminal import on_interrupt
    calls = []
    with on_interrupt(lambda: calls.append(1)):
        os.kill(os.getpid(), signal.SIGINT)
        assert calls == [1]
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
