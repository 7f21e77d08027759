"""Windows that show SpaceFlight frames and turn keys into game actions: pyglet (OpenGL) or Tk.

Both displays have the same small interface (`Display`, in base.py), so the window loop
(game.window_loop) does not know which one it drives:

    display = open_display("auto", window_size=(1036, 583), frame_size=(518, 292), ...)
    display.poll(sink)              # handle window events; keys become sink.press/release(action)
    display.present(frame, blocks)  # show an RGB uint8 frame (row 0 = top) and text overlays
    display.set_fullscreen(True)
    display.close()

"auto" tries pyglet first and falls back to Tk when pyglet cannot open a window or the OpenGL
context is older than 3.3; the reason is given to `notice` in one line. When neither can open a
window, open_display raises NoDisplayError. Backends are imported only when asked for, so this
module is cheap to import and works without any display at all.

Keys (the same on both displays, game.input.KEY_NAME_ACTIONS): WASD and the arrow keys move,
SPACE fires, R restarts, P pauses, F3 toggles the stats overlay, F11 toggles fullscreen, Esc quits.
"""

from __future__ import annotations

import os
import sys

from .base import Display, DisplayUnavailable, NoDisplayError

DISPLAY_KINDS = ("auto", "pyglet", "tk")
SCALE_MODES = ("nearest", "linear")
WINDOW_TITLE = "SpaceFlight"


def display_server_available(environ=None, platform: str | None = None) -> bool:
    """Whether a window could be opened at all: on Linux and other X11/Wayland systems that
    means DISPLAY or WAYLAND_DISPLAY is set; Windows and macOS always have a desktop."""
    environ = os.environ if environ is None else environ
    platform = sys.platform if platform is None else platform
    if platform.startswith(("win", "cygwin", "darwin")):
        return True
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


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
