"""What every display is: the Display interface, its errors, and the key tracking both share.

The backends (pyglet_display, tk_display) build on this module; game.display opens one of them.
"""

from __future__ import annotations


class DisplayUnavailable(RuntimeError):
    """One display backend cannot open a window here (the message says why, in one line)."""


class NoDisplayError(RuntimeError):
    """No display backend could open a window (the message gives every backend's reason)."""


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
        (see game.input.KEY_NAME_ACTIONS), losing the focus releases every action held, closing the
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


def one_line(error: BaseException) -> str:
    """An exception as one short line: its type and first line of message."""
    text = str(error).strip().splitlines()
    first = text[0] if text else ""
    name = type(error).__name__
    return f"{name}: {first}" if first else name
