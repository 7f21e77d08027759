"""The OpenGL display: a pyglet window showing each frame as one texture, scaled by the GPU.

One RGB texture of the frame size is created once. Each frame is uploaded into it with
glTexSubImage2D straight from the numpy array (ImageData.blit_into with a pointer to the frame's
memory: no copy and no per-pixel work in Python). The frame's rows are top first while OpenGL's
texture rows are bottom first, so instead of reordering the rows we draw the texture through a
vertically flipped region (pyglet's get_transform(flip_y=True)). The sprite is scaled to fit the
window with its aspect kept (black bars elsewhere); the texture's filters (GL_NEAREST or
GL_LINEAR) decide how it is scaled. Text overlays are pyglet labels drawn over it.

Held keys come from a pyglet KeyStateHandler, key-down and key-up events from our own handler:
the events drive game.display.KeyTracker, and the KeyStateHandler is consulted each poll to
release keys whose release event was missed (the handler also clears itself on focus loss).
"""

from __future__ import annotations

import ctypes
import os

import numpy as np

from game.input import KEY_NAME_ACTIONS

from .base import Display, DisplayUnavailable, KeyTracker, fit_rect, one_line

REQUIRED_GL = (3, 3)
MIN_WINDOW = (160, 90)


def keep_llvmpipe_on_the_presenting_thread(environ=os.environ) -> None:
    """Ask Mesa's llvmpipe (the software OpenGL of machines without GPU drivers) to draw on the
    thread that presents instead of on worker threads of its own, unless the user chose a count:
    the window leaves the display one core (game.render_thread.window_kernel_threads), and
    llvmpipe's threads on the render thread's core slowed the render. Other drivers ignore it."""
    environ.setdefault("LP_NUM_THREADS", "0")


def _import_pyglet():
    """pyglet with no hidden shadow window (it would be a second X window)."""
    keep_llvmpipe_on_the_presenting_thread()   # (read when the first context is made)
    import pyglet
    pyglet.options["shadow_window"] = False
    import pyglet.gl          # noqa: F401  (after the option)
    import pyglet.sprite      # noqa: F401
    import pyglet.text        # noqa: F401
    import pyglet.window      # noqa: F401
    return pyglet


class PygletDisplay(Display):
    """A resizable pyglet window with an OpenGL 3.3+ context (see the module docstring)."""

    name = "pyglet"

    def __init__(self, *, window_size, frame_size, scale="nearest", fullscreen=False,
                 title="SpaceFlight"):
        try:
            pyglet = _import_pyglet()
        except Exception as e:                 # no libGL, no X display, ...
            raise DisplayUnavailable(f"cannot load pyglet: {one_line(e)}") from None
        self._pyglet = pyglet
        gl = pyglet.gl
        key = pyglet.window.key
        self.frame_w, self.frame_h = int(frame_size[0]), int(frame_size[1])
        try:
            config = gl.Config(major_version=REQUIRED_GL[0], minor_version=REQUIRED_GL[1],
                               double_buffer=True, depth_size=0)
            self.window = pyglet.window.Window(
                width=int(window_size[0]), height=int(window_size[1]), caption=title,
                resizable=True, vsync=False, config=config)
        except Exception as e:
            raise DisplayUnavailable(one_line(e)) from None
        info = self.window.context.get_info()
        if not info.have_version(*REQUIRED_GL):
            version = ".".join(str(v) for v in info.get_version())
            self.window.close()
            raise DisplayUnavailable(f"OpenGL {version} ({info.get_renderer()}), "
                                     f"3.3 is needed")
        self.gl_renderer = info.get_renderer()
        self.window.set_minimum_size(*MIN_WINDOW)

        gl_filter = gl.GL_NEAREST if scale == "nearest" else gl.GL_LINEAR
        self.texture = pyglet.image.Texture.create(
            self.frame_w, self.frame_h, internalformat=gl.GL_RGB8, min_filter=gl_filter,
            mag_filter=gl_filter, fmt=gl.GL_RGB)
        self._upload = pyglet.image.ImageData(self.frame_w, self.frame_h, "RGB",
                                              b"", pitch=self.frame_w * 3)
        region = self.texture.get_transform(flip_y=True)   # top row of the frame at the top
        region.anchor_x = 0
        region.anchor_y = 0
        self.batch = pyglet.graphics.Batch()
        self._picture_group = pyglet.graphics.Group(order=0)
        self._shadow_group = pyglet.graphics.Group(order=1)
        self._text_group = pyglet.graphics.Group(order=2)
        # opaque: blending ONE/ZERO (a plain copy, which llvmpipe does without reading back)
        self.sprite = pyglet.sprite.Sprite(region, 0, 0, blend_src=gl.GL_ONE,
                                           blend_dest=gl.GL_ZERO, batch=self.batch,
                                           group=self._picture_group)
        self._placed = None                     # (window w, h) the sprite was placed for
        self._rect = (0, 0, self.frame_w, self.frame_h)
        self._labels: dict[str, list] = {}     # block key -> [(shadow, label), ...]
        self._shown: dict[str, object] = {}    # block key -> block currently in the labels
        self._layout_for = None

        self.keys = key.KeyStateHandler()
        self._key_actions = {}
        for symbol_name in dir(key):
            action = KEY_NAME_ACTIONS.get(symbol_name.lower())
            if action is not None and isinstance(getattr(key, symbol_name), int):
                self._key_actions[getattr(key, symbol_name)] = action
        self._tracker = KeyTracker()
        self._sink = None
        self.closed = False
        self.needs_redraw = True
        self._switched = False
        # Our handlers first, the KeyStateHandler last: handlers pushed later run first, and
        # ours return EVENT_HANDLED only for Esc (so pyglet's default does not close the window).
        self.window.push_handlers(
            on_key_press=self._on_key_press, on_key_release=self._on_key_release,
            on_close=self._on_close, on_deactivate=self._on_deactivate,
            on_resize=self._on_resize, on_expose=self._on_expose)
        self.window.push_handlers(self.keys)
        if fullscreen:      # after opening at window_size: that is the size F11 goes back to
            self.set_fullscreen(True)

    # -- events --

    def _on_key_press(self, symbol, modifiers):
        action = self._key_actions.get(symbol)
        if action is not None and self._sink is not None:
            self._tracker.key_down(symbol, action, self._sink)
            return self._pyglet.event.EVENT_HANDLED
        return None

    def _on_key_release(self, symbol, modifiers):
        if self._sink is not None:
            self._tracker.key_up(symbol, self._sink)
        return None

    def _on_close(self):
        self.closed = True
        if self._sink is not None:
            self._sink.request_close()
        return self._pyglet.event.EVENT_HANDLED

    def _on_deactivate(self):
        if self._sink is not None:
            self._tracker.release_all(self._sink)
        return None

    def _on_resize(self, width, height):
        self.needs_redraw = True
        return None                            # pyglet's own handler sets the viewport

    def _on_expose(self):
        self.needs_redraw = True
        return None

    def poll(self, sink) -> None:
        if self.closed:
            return
        self._sink = sink
        self.window.dispatch_events()
        if self._switched:
            self._forget_held_keys(sink)
        for symbol in self._tracker.held_keys():
            if not self.keys[symbol]:          # its release was missed (focus change, ...)
                self._tracker.key_up(symbol, sink)

    # -- drawing --

    @property
    def window_size(self) -> tuple[int, int]:
        return self.window.width, self.window.height

    @property
    def fullscreen(self) -> bool:
        return bool(self.window.fullscreen)

    def set_fullscreen(self, on: bool) -> None:
        try:
            self.window.set_fullscreen(bool(on))
            self.window.activate()     # the new X window needs the keyboard focus (no WM: Xvfb)
        except Exception:                      # no window manager (Xvfb): keep the window
            pass
        self._switched = True
        self.needs_redraw = True

    def _forget_held_keys(self, sink) -> None:
        """After a fullscreen switch: pyglet recreates the X window to switch, and key releases
        during the switch can be lost, so forget every key held, ours and pyglet's (on X11
        pyglet ignores a press of a key it believes still down, taking it for an auto-repeat;
        it records the press after our handler returns, hence this runs after dispatching)."""
        self._switched = False
        self._tracker.release_all(sink)
        self.keys.data.clear()
        pressed = getattr(self.window, "pressed_keys", None)
        if isinstance(pressed, set):
            pressed.clear()

    def _place(self) -> None:
        size = self.window_size
        if size == self._placed:
            return
        x, y, w, h = fit_rect(self.frame_w, self.frame_h, *size)
        self.sprite.update(x=x, y=size[1] - y - h, scale_x=w / self.frame_w,
                           scale_y=h / self.frame_h)
        self._rect = (x, y, w, h)
        self._placed = size
        self._shown.clear()                    # text positions depend on the picture rect

    def present(self, frame, blocks=()) -> None:
        if self.closed:
            return
        frame = np.asarray(frame)
        if frame.shape != (self.frame_h, self.frame_w, 3) or frame.dtype != np.uint8:
            raise ValueError(f"frame must be uint8 ({self.frame_h}, {self.frame_w}, 3), got "
                             f"{frame.dtype} {frame.shape}")
        if not frame.flags.c_contiguous:
            frame = np.ascontiguousarray(frame)
        self.window.switch_to()
        self._upload.set_bytes("RGB", self.frame_w * 3, frame.ctypes.data_as(ctypes.c_void_p))
        self.texture.blit_into(self._upload, 0, 0, 0)
        self._upload.set_bytes("RGB", self.frame_w * 3, b"")   # keep no pointer to the frame
        self._place()
        self._update_text(blocks)
        self.window.clear()
        self.batch.draw()
        self.window.flip()
        self.needs_redraw = False

    def _update_text(self, blocks) -> None:
        from game.overlay import ANCHOR_CENTER, SHADOW_COLOUR, block_layout
        pyglet = self._pyglet
        wanted = {b.key: b for b in blocks}
        for key in list(self._shown):
            if key not in wanted:
                for shadow, label in self._labels.get(key, ()):
                    shadow.visible = label.visible = False
                del self._shown[key]
        x0, y0, pw, ph = self._rect
        win_h = self.window.height
        for key, block in wanted.items():
            if self._shown.get(key) == block:
                continue
            pairs = self._labels.setdefault(key, [])
            while len(pairs) < len(block.lines):
                pairs.append(tuple(
                    pyglet.text.Label("", x=0, y=0, anchor_y="top", batch=self.batch,
                                      group=group)
                    for group in (self._shadow_group, self._text_group)))
            centred = block.anchor == ANCHOR_CENTER
            for i, (shadow, label) in enumerate(pairs):
                if i >= len(block.lines):
                    shadow.visible = label.visible = False
                    continue
                x, y, h = block_layout(block, pw, ph)[i]
                gx = x0 + x
                gy = win_h - (y0 + y)
                off = max(1, h // 12)
                size_pt = h * 0.8 * 0.75        # pixels per line -> glyph size in points
                colour = block.line_colour(i)
                for lab, dx, dy, rgb in ((shadow, off, -off, SHADOW_COLOUR),
                                         (label, 0, 0, colour)):
                    lab.begin_update()
                    lab.text = block.lines[i]
                    lab.font_size = size_pt
                    lab.anchor_x = "center" if centred else "left"
                    lab.x, lab.y = gx + dx, gy + dy
                    lab.color = (*rgb, 255)
                    lab.end_update()
                    lab.visible = True
            self._shown[key] = block

    def close(self) -> None:
        if getattr(self, "window", None) is not None:
            try:
                self.window.close()
            except Exception:
                pass
            self.window = None
        self.closed = True
