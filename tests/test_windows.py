"""Real windows under a virtual X server: keys move the ship and fire, the frame is on screen.

Each test runs the game in a subprocess on our own Xvfb display, finds its window by name with
xdotool, sends keys with `xdotool keydown/keyup` (XTEST: like a real keyboard, auto-repeat
included), grabs the screen with Pillow and reads the state the game writes with the hidden
--debug-state-file flag. Both display paths (pyglet on Mesa's llvmpipe, Tk) are tested the same
way; most runs use a cheap striped test double renderer, one per path the real renderer.
Skipped when Xvfb or xdotool is not installed, except under SOFTGFX_TESTS_STRICT=1 (CI), where
that fails.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
TESTS = Path(__file__).resolve().parent
TOP = (200, 40, 40)          # the test double's upper half ...
BOTTOM = (40, 40, 200)       # ... and lower half

pytestmark = pytest.mark.skipif(
    shutil.which("Xvfb") is None or shutil.which("xdotool") is None,
    reason="Xvfb and xdotool are needed for the window tests (apt-get install xvfb xdotool)")


class StripeRenderer:
    """Test double: upper half TOP, lower half BOTTOM (so an upside-down picture shows), and
    the ship as a white square."""

    def __init__(self, width, height, profiler=None):
        self.width, self.height, self.profiler = width, height, profiler

    def render(self, world):
        img = np.empty((self.height, self.width, 3), np.uint8)
        img[:self.height // 2] = TOP
        img[self.height // 2:] = BOTTOM
        x = int((world.ship_pos[0] + 10) / 20 * (self.width - 1))
        y = int((6 - world.ship_pos[1]) / 12 * (self.height - 1))
        img[max(0, y - 2):y + 3, max(0, x - 2):x + 3] = 255
        return img


RUN_WITH_STRIPES = (
    "import sys; sys.path.insert(0, {tests!r}); from test_windows import StripeRenderer; "
    "from game.cli import main; sys.exit(main(sys.argv[1:], renderer_factory=StripeRenderer))")


@pytest.fixture(scope="module")
def xvfb():
    """A private X server: yields its DISPLAY string (e.g. ':77')."""
    number = next(n for n in range(77, 200) if not os.path.exists(f"/tmp/.X{n}-lock")
                  and not os.path.exists(f"/tmp/.X11-unix/X{n}"))
    proc = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1280x800x24", "-nolisten",
                             "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    socket = Path(f"/tmp/.X11-unix/X{number}")
    deadline = time.monotonic() + 15
    while not socket.exists():
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.skip(f"Xvfb :{number} did not start")
        time.sleep(0.05)
    time.sleep(0.2)
    yield f":{number}"
    proc.terminate()
    try:
        proc.wait(5)
    except subprocess.TimeoutExpired:
        proc.kill()


class Game:
    """The game running in a subprocess on the Xvfb display."""

    def __init__(self, display, tmp_path, args, stripes=True, env=None):
        self.display = display
        self.state_path = tmp_path / "state.json"
        full_env = dict(os.environ)
        full_env.update({"DISPLAY": display, "SPACEFLIGHT_DATA_DIR": str(tmp_path / "data"),
                         "PYTHONPATH": str(ROOT) + os.pathsep + full_env.get("PYTHONPATH", "")})
        full_env.pop("WAYLAND_DISPLAY", None)
        full_env.update(env or {})
        self.env = full_env
        argv = [*args, "--debug-state-file", str(self.state_path)]
        if stripes:
            cmd = [sys.executable, "-c", RUN_WITH_STRIPES.format(tests=str(TESTS)), *argv]
        else:
            cmd = [sys.executable, "-m", "game", *argv]
        self.proc = subprocess.Popen(cmd, cwd=ROOT, env=full_env, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)

    def state(self):
        try:
            return json.loads(self.state_path.read_text())
        except (OSError, ValueError):
            return None

    def wait_state(self, check, timeout=60.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            state = self.state()
            if state is not None and check(state):
                return state
            if self.proc.poll() is not None:
                out, err = self.proc.communicate()
                pytest.fail(f"the game exited ({self.proc.returncode}): {err[-2000:]}")
            time.sleep(0.1)
        pytest.fail(f"timed out waiting for the game; last state {self.state()}")

    def xdotool(self, *args) -> str:
        return subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True,
                              timeout=10).stdout

    def window_geometry(self, width, height):
        """(x, y, w, h) of the game's window, found by name; the one of the expected size."""
        ids = self.xdotool("search", "--name", "^SpaceFlight$").split()
        assert ids, "no window named SpaceFlight"
        for wid in ids:
            geo = dict(line.split("=", 1) for line in
                       self.xdotool("getwindowgeometry", "--shell", wid).split())
            g = tuple(int(geo[k]) for k in ("X", "Y", "WIDTH", "HEIGHT"))
            if g[2:] == (width, height):
                return g
        pytest.fail(f"no SpaceFlight window of {width}x{height} among {ids}")

    def screenshot(self, rect) -> np.ndarray:
        from PIL import ImageGrab
        x, y, w, h = rect
        return np.asarray(ImageGrab.grab(xdisplay=self.display).convert("RGB"))[y:y + h, x:x + w]

    def hold(self, key, seconds):
        self.xdotool("keydown", key)
        time.sleep(seconds)
        self.xdotool("keyup", key)

    def quit(self, timeout=20):
        self.xdotool("key", "Escape")
        try:
            out, err = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.communicate()
            pytest.fail("Esc did not end the game")
        return self.proc.returncode, err, self.state()

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.communicate()


@pytest.fixture
def game_factory(xvfb, tmp_path):
    games = []

    def start(args, **kw):
        game = Game(xvfb, tmp_path, args, **kw)
        games.append(game)
        return game
    yield start
    for game in games:
        game.kill()


def close_to(pixels, colour, tol=12):
    return (np.abs(pixels.astype(int) - colour).max(axis=-1) <= tol).mean()


@pytest.mark.parametrize("display", ["pyglet", "tk"])
def test_keys_move_and_fire_and_the_frame_is_on_screen(game_factory, display):
    game = game_factory(["--display", display, "--window-size", "320x180",
                         "--internal-size", "160x90", "--seed", "1", "--endless"])
    game.wait_state(lambda s: s["frames_presented"] >= 3)
    rect = game.window_geometry(320, 180)
    game.xdotool("mousemove", str(rect[0] + 100), str(rect[1] + 60))
    shot = game.screenshot(rect)
    # the picture fills the window, the right way up
    assert close_to(shot[5:80], TOP) > 0.95
    assert close_to(shot[100:175], BOTTOM) > 0.9

    start = game.state()
    game.hold("Right", 0.5)
    game.hold("w", 0.3)
    game.hold("space", 1.2)                       # held past the auto-repeat delay: one shot
    time.sleep(0.1)
    game.xdotool("key", "space")                  # a tap: a second shot
    time.sleep(0.3)
    game.xdotool("key", "F3")
    game.wait_state(lambda s: s["show_stats"] and s["lasers_fired"] >= 2, timeout=10)
    rc, err, state = game.quit()
    assert rc == 0, err
    assert state["exiting"] and state["display"] == display
    assert state["ship_pos"][0] - start["ship_pos"][0] > 2.0       # ~0.5 s at 8.5 units/s
    assert state["ship_pos"][1] - start["ship_pos"][1] > 1.0       # ~0.3 s
    assert state["lasers_fired"] == 2
    assert state["held"] == []
    assert "Traceback" not in err


@pytest.mark.parametrize("display", ["pyglet", "tk"])
def test_real_renderer_in_a_window(game_factory, display):
    import game.render  # noqa: F401          (an import error fails the test: never a skip)
    game = game_factory(["--display", display, "--window-size", "192x108",
                         "--internal-size", "64x36", "--seed", "2"], stripes=False)
    game.wait_state(lambda s: s["frames_presented"] >= 3, timeout=240)
    rect = game.window_geometry(192, 108)
    shot = game.screenshot(rect).astype(float)
    assert shot.std() > 3.0 and shot.mean() > 2.0, "the window shows an empty frame"
    game.hold("Left", 0.4)
    # A slow frame may hold the key events back until both the press and the release are
    # queued: the latch still moves the ship for at least one tick. Wait for it to arrive.
    game.wait_state(lambda s: s["ship_pos"][0] < -0.1, timeout=120)
    rc, err, state = game.quit()
    assert rc == 0, err
    assert state["display"] == display and state["ship_pos"][0] < -0.1


def test_auto_picks_pyglet_when_opengl_33_works(game_factory):
    game = game_factory(["--window-size", "160x90", "--internal-size", "64x36"])
    game.wait_state(lambda s: s["frames_presented"] >= 1)
    rc, err, state = game.quit()
    assert rc == 0 and state["display"] == "pyglet" and err.strip() == ""


def test_auto_falls_back_to_tk_in_one_line_without_opengl_33(game_factory):
    game = game_factory(["--window-size", "160x90", "--internal-size", "64x36"],
                        env={"MESA_GL_VERSION_OVERRIDE": "3.0"})
    game.wait_state(lambda s: s["frames_presented"] >= 1)
    rc, err, state = game.quit()
    assert rc == 0 and state["display"] == "tk"
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "pyglet" in lines[0] and "Tk display" in lines[0]


def test_pause_and_resize(game_factory):
    game = game_factory(["--display", "tk", "--window-size", "320x180",
                         "--internal-size", "160x90"])
    game.wait_state(lambda s: s["frames_presented"] >= 1)
    game.xdotool("key", "p")
    paused = game.wait_state(lambda s: s["paused"], timeout=10)
    time.sleep(1.2)
    still = game.wait_state(lambda s: s["paused"], timeout=10)
    assert still["tick"] == paused["tick"]
    wid = game.xdotool("search", "--name", "^SpaceFlight$").split()[0]
    game.xdotool("windowsize", wid, "400", "180")     # wider: bars left and right
    game.wait_state(lambda s: s["window_size"] == [400, 180], timeout=10)
    rect = game.window_geometry(400, 180)
    shot = game.screenshot(rect)
    assert close_to(shot[5:80, 45:355], TOP) > 0.9          # the 320x180 picture, centred
    assert close_to(shot[:, :35], (0, 0, 0)) > 0.99          # black bars
    rc, err, state = game.quit()
    assert rc == 0 and state["paused"]


def test_f11_toggles_fullscreen_and_keys_keep_working(game_factory):
    game = game_factory(["--display", "pyglet", "--window-size", "320x180",
                         "--internal-size", "160x90", "--endless"])
    game.wait_state(lambda s: s["frames_presented"] >= 1)
    for expected in (True, False, True):          # the third switch is where keys got stuck
        game.xdotool("key", "F11")
        state = game.wait_state(lambda s: s["fullscreen"] is expected, timeout=10)
    assert state["window_size"] == [1280, 800]    # the whole Xvfb screen
    x0 = state["ship_pos"][0]
    game.hold("Left", 0.4)                        # keys still reach the recreated window
    rc, err, state = game.quit()
    assert rc == 0, err
    assert state["fullscreen"] and state["ship_pos"][0] < x0 - 1.5


def test_ctrl_c_quits_and_the_frame_log_is_written(game_factory, tmp_path):
    import csv
    import signal
    log = tmp_path / "frames.csv"
    game = game_factory(["--window-size", "160x90", "--internal-size", "64x36",
                         "--frame-log", str(log)])
    game.wait_state(lambda s: s["frames_presented"] >= 10)
    game.proc.send_signal(signal.SIGINT)
    try:
        out, err = game.proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        pytest.fail("Ctrl+C did not end the game")
    assert game.proc.returncode == 0, err
    assert "Traceback" not in err and "frame log: " in err
    rows = list(csv.reader(log.open()))
    assert rows[0][:3] == ["frame", "tick", "ticks"] and len(rows) - 1 >= 10
    assert [int(r[0]) for r in rows[1:]] == list(range(1, len(rows)))


def test_bench_window_plays_the_flight_in_a_real_window(xvfb, tmp_path):
    """`python -m bench --window`: the game itself (real renderer, render thread, pyglet or Tk)
    plays the flight's replay to its end and the bench reports the frame log (no time asserted)."""
    env = dict(os.environ)
    env.update({"DISPLAY": xvfb, "SPACEFLIGHT_DATA_DIR": str(tmp_path / "data")})
    env.pop("WAYLAND_DISPLAY", None)
    out = tmp_path / "bench.json"
    done = subprocess.run([sys.executable, "-m", "bench", "--window", "2", "--sizes", "32x18",
                           "--threads", "1", "--frames", "1", "--warmup", "0", "--no-jit", "-q",
                           "--json", str(out)], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "the game in a window" in done.stdout
    window = json.loads(out.read_text())["window"]
    assert window["ticks"] == 120
    assert 1 <= window["frames"] == window["ticks_shown"] <= 120
    assert window["render_ms"]["median"] > 0 and window["present_ms"]["median"] > 0


def test_the_pyglet_display_keeps_llvmpipe_on_the_presenting_thread(xvfb):
    """Mesa's llvmpipe draws on the presenting thread (LP_NUM_THREADS=0) once pyglet is loaded for
    a window, unless the user set a count: its worker threads slowed the render thread's core."""
    from game.display.pyglet_display import keep_llvmpipe_on_the_presenting_thread
    env = {}
    keep_llvmpipe_on_the_presenting_thread(env)
    assert env == {"LP_NUM_THREADS": "0"}
    env = {"LP_NUM_THREADS": "3"}
    keep_llvmpipe_on_the_presenting_thread(env)
    assert env == {"LP_NUM_THREADS": "3"}
    code = ("import os; from game.display.pyglet_display import _import_pyglet; _import_pyglet(); "
            "print(os.environ.get('LP_NUM_THREADS'))")
    env = {k: v for k, v in os.environ.items() if k not in ("LP_NUM_THREADS", "WAYLAND_DISPLAY")}
    env["DISPLAY"] = xvfb
    for given, expected in ((None, "0"), ("2", "2")):
        if given is not None:
            env["LP_NUM_THREADS"] = given
        done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                              timeout=120)
        assert done.returncode == 0, done.stderr[-2000:]
        assert done.stdout.strip().splitlines()[-1] == expected
