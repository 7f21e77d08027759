"""Windows that show SpaceFlight frames and turn keys into game actions: pyglet (OpenGL) or Tk.

Both displays have the same small interface (`Display`), so the main loop in game.app does not
know which one it drives:

    display = open_display("auto", window_size=(1036, 583), frame_size=(518, 292), ...)
    display.poll(sink)              # handle window events; keys become sink.press/release(action)
    display.present(frame, blocks)  # show an RGB uint8 frame (row 0 = top) and text overlays
    display.set_fullscreen(True)
    display.close()

"auto" tries pyglet first and falls back to Tk when pyglet cannot open a window or the OpenGL
context is older than 3.3; the reason is given to `notice` in one line. When neither can open a
window, open_display raises NoDisplayError. Backends are imported only when asked for, so this
module is cheap to import and works without any display at all.

Keys (the same on both displays): WASD and the arrow keys move, SPACE fires, R restarts, P
pauses, F3 toggles the stats overlay, F11 toggles fullscreen, Esc quits.
"""

from __future__ import annotations

import os
import sys

# Game actions: held state goes to the simulation (see game.app.InputLatch).
ACTION_UP = "up"
ACTION_DOWN = "down"
ACTION_LEFT = "left"
ACTION_RIGHT = "right"
ACTION_FIRE = "fire"
ACTION_RESTART = "restart"
GAME_ACTIONS = (ACTION_UP, ACTION_DOWN, ACTION_LEFT, ACTION_RIGHT, ACTION_FIRE, ACTION_RESTART)

# Application commands: act once per key press.
ACTION_PAUSE = "pause"
ACTION_QUIT = "quit"
ACTION_STATS = "stats"
ACTION_FULLSCREEN = "fullscreen"
COMMAND_ACTIONS = (ACTION_PAUSE, ACTION_QUIT, ACTION_STATS, ACTION_FULLSCREEN)

# Key names (lower case, as both toolkits spell them after normalisation) -> action.
KEY_NAME_ACTIONS = {
    "w": ACTION_UP, "up": ACTION_UP,
    "s": ACTION_DOWN, "down": ACTION_DOWN,
    "a": ACTION_LEFT, "left": ACTION_LEFT,
    "d": ACTION_RIGHT, "right": ACTION_RIGHT,
    "space": ACTION_FIRE,
    "r": ACTION_RESTART,
    "p": ACTION_PAUSE,
    "escape": ACTION_QUIT,
    "f3": ACTION_STATS,
    "f11": ACTION_FULLSCREEN,
}

DISPLAY_KINDS = ("auto", "pyglet", "tk")
SCALE_MODES = ("nearest", "linear")
WINDOW_TITLE = "SpaceFlight"


class DisplayUnavailable(RuntimeError):
    """One display backend cannot open a window here (the message says why, in one line)."""


class NoDisplayError(RuntimeError):
    """No display backend could open a window (the message gives every backend's reason)."""


def display_server_available(environ=None, platform: str | None = None) -> bool:
    """Whether a window could be opened at all: on Linux and other X11/Wayland systems that
    means DISPLAY or WAYLAND_DISPLAY is set; Windows and macOS always have a desktop."""
    environ = os.environ if environ is None else environ
    platform = sys.platform if platform is None else platform
    if platform.startswith(("win", "cygwin", "darwin")):
        return True
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


def fit_rect(src_w: int, src_h: int, dst_w: int, dst_h: int) -> tuple[int, int, int, int]:
    """The largest rectangle of the aspect src_w:src_h centred in a dst_w x dst_h window.

    Returns (x, y, w, h) with (x, y) the top-left corner in window pixels (y down); the bars
    left over (letterbox or pillarbox) are at most one pixel uneven. Never smaller than 1x1.
    """
    if min(src_w, src_h) <= 0:
        raise ValueError(f"frame size must be positive, got {src_w}x{src_h}")
    dst_w, dst_h = max(1, int(dst_w)), max(1, int(dst_h))
    if dst_w * src_h <= dst_h * src_w:           # window narrower than the frame: bars top/bottom
        w = dst_w
        h = max(1, (dst_w * src_h + src_w // 2) // src_w)
    else:                                        # window wider: bars left/right
        h = dst_h
        w = max(1, (dst_h * src_w + src_h // 2) // src_h)
    w, h = min(w, dst_w), min(h, dst_h)
    return (dst_w - w) // 2, (dst_h - h) // 2, w, h


class KeyTracker:
    """Physical keys held -> actions pressed and released, for a sink with press/release.

    Several keys share an action (W and Up): the action is pressed when its first key goes
    down and released when its last key comes up. A key that is already down going down again
    (keyboard auto-repeat) is ignored, so an action is never pressed twice without a release.
    """

    def __init__(self):
        self._held: dict[object, str] = {}       # key id -> action

    def key_down(self, key_id, action: str, sink) -> None:
        if key_id in self._held:
            return
        first = action not in self._held.values()
        self._held[key_id] = action
        if first:
            sink.press(action)

    def key_up(self, key_id, sink) -> None:
        action = self._held.pop(key_id, None)
        if action is not None and action not in self._held.values():
            sink.release(action)

    def held_keys(self) -> tuple:
        return tuple(self._held)

    def release_all(self, sink) -> None:
        for key_id in list(self._held):
            self.key_up(key_id, sink)


class Display:
    """What the main loop needs of a window (pyglet_display.PygletDisplay, tk_display.TkDisplay).

    Attributes: name ("pyglet" or "tk"), closed (the user closed the window), fullscreen.
    """

    name = "none"
    closed = False
    fullscreen = False

    def poll(self, sink) -> None:
        """Handle pending window events. Keys call sink.press(action) / sink.release(action)
        (see KEY_NAME_ACTIONS), losing the focus releases every action held, closing the
        window calls sink.request_close()."""
        raise NotImplementedError

    def present(self, frame, blocks=()) -> None:
        """Show `frame` (uint8 (h, w, 3), row 0 = top, the frame_size given at opening) scaled
        to fit the window with its aspect kept, and the overlay TextBlocks over it."""
        raise NotImplementedError

    @property
    def window_size(self) -> tuple[int, int]:
        raise NotImplementedError

    def set_fullscreen(self, on: bool) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError


def open_display(kind: str, *, window_size, frame_size, scale: str = "nearest",
                 fullscreen: bool = False, title: str = WINDOW_TITLE, notice=None) -> Display:
    """Open a window of the given kind ("auto", "pyglet" or "tk").

    "auto" tries pyglet, then Tk; when it falls back, `notice` (a callable taking one line)
    is told why. Raises DisplayUnavailable when an explicitly chosen backend fails and
    NoDisplayError when "auto" finds no backend that works.
    """
    if kind not in DISPLAY_KINDS:
        raise ValueError(f"display must be one of {', '.join(DISPLAY_KINDS)}, got {kind!r}")
    if scale not in SCALE_MODES:
        raise ValueError(f"scale must be one of {', '.join(SCALE_MODES)}, got {scale!r}")
    options = dict(window_size=tuple(window_size), frame_size=tuple(frame_size), scale=scale,
                   fullscreen=bool(fullscreen), title=title)
    if kind == "pyglet":
        return _open_pyglet(options)
    if kind == "tk":
        return _open_tk(options)
    try:
        return _open_pyglet(options)
    except DisplayUnavailable as e:
        pyglet_reason = str(e)
    try:
        display = _open_tk(options)
    except DisplayUnavailable as e:
        raise NoDisplayError(f"pyglet: {pyglet_reason}; tk: {e}") from None
    if notice is not None:
        notice(f"no OpenGL 3.3 window with pyglet ({pyglet_reason}); using the Tk display")
    return display


def _open_pyglet(options) -> Display:
    from .pyglet_display import PygletDisplay
    return PygletDisplay(**options)


def _open_tk(options) -> Display:
    from .tk_display import TkDisplay
    return TkDisplay(**options)


def one_line(error: BaseException) -> str:
    """An exception as one short line: its type and first line of message."""
    text = str(error).strip().splitlines()
    first = text[0] if text else ""
    name = type(error).__name__
    return f"{name}: {first}" if first else name
