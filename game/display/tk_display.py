"""The display without OpenGL: a Tk window showing each frame through one Pillow PhotoImage.

The PhotoImage is created once for the size the picture has in the window (again only when the
window is resized) and each frame is pasted into it. Scaling to the window is Pillow's resize,
nearest or bilinear (about 0.6 ms and 4 ms for 518x292 -> 1036x583); the picture is
centred on a black canvas with its aspect kept. Text overlays are canvas text items, changed
only when their text changes.

Keys: Tk reports KeyPress/KeyRelease. X keyboard auto-repeat turns a held key into a stream of
release+press pairs with the same timestamp; a release is therefore held back until the next
press of that key (same timestamp: an auto-repeat, both are dropped) or until it is older than
AUTO_REPEAT_GRACE seconds (a real release).
"""

from __future__ import annotations

import time

import numpy as np

from game.input import KEY_NAME_ACTIONS

from .base import Display, DisplayUnavailable, KeyTracker, fit_rect, one_line

AUTO_REPEAT_GRACE = 0.05
MIN_WINDOW = (160, 90)
FONT_FAMILY = "Helvetica"


class TkDisplay(Display):
    """A resizable Tk window (see the module docstring)."""

    name = "tk"

    def __init__(self, *, window_size, frame_size, scale="nearest", fullscreen=False,
                 title="SpaceFlight"):
        try:
            import tkinter
            from PIL import Image, ImageTk
            self._tk = tkinter
            self._Image = Image
            self._ImageTk = ImageTk
            self.root = tkinter.Tk()
        except Exception as e:
            raise DisplayUnavailable(one_line(e)) from None
        self.frame_w, self.frame_h = int(frame_size[0]), int(frame_size[1])
        self._resample = Image.Resampling.NEAREST if scale == "nearest" \
            else Image.Resampling.BILINEAR
        root = self.root
        root.title(title)
        root.geometry(f"{int(window_size[0])}x{int(window_size[1])}")
        root.minsize(*MIN_WINDOW)
        root.configure(background="black")
        self.canvas = tkinter.Canvas(root, width=int(window_size[0]), height=int(window_size[1]),
                                     background="black", highlightthickness=0, borderwidth=0)
        self.canvas.pack(fill=tkinter.BOTH, expand=True)
        self._canvas_size = (int(window_size[0]), int(window_size[1]))
        self._photo = None
        self._photo_size = None
        self._image_item = self.canvas.create_image(0, 0, anchor=tkinter.NW)
        self._rect = (0, 0, self.frame_w, self.frame_h)
        self._texts: dict[str, list] = {}       # block key -> [(shadow item, text item), ...]
        self._shown: dict[str, object] = {}
        self._fonts: dict[int, tuple] = {}
        self._tracker = KeyTracker()
        self._pending_release: dict[int, tuple] = {}   # keycode -> (event time, wall time)
        self._sink = None
        self.closed = False
        self.needs_redraw = True
        self._fullscreen = False
        root.protocol("WM_DELETE_WINDOW", self._on_close)
        root.bind("<KeyPress>", self._on_key_press)
        root.bind("<KeyRelease>", self._on_key_release)
        root.bind("<FocusOut>", self._on_focus_out)
        self.canvas.bind("<Configure>", self._on_configure)
        if fullscreen:
            self.set_fullscreen(True)
        try:
            root.update()
            root.focus_force()
        except tkinter.TclError as e:
            raise DisplayUnavailable(one_line(e)) from None

    # -- events --

    def _on_close(self):
        self.closed = True
        if self._sink is not None:
            self._sink.request_close()

    def _on_focus_out(self, event):
        if event.widget is self.root and self._sink is not None:
            self._pending_release.clear()
            self._tracker.release_all(self._sink)

    def _on_configure(self, event):
        size = (max(1, event.width), max(1, event.height))
        if size != self._canvas_size:
            self._canvas_size = size
            self.needs_redraw = True

    def _on_key_press(self, event):
        if self._sink is None:
            return
        code = event.keycode
        pending = self._pending_release.pop(code, None)
        if pending is not None:
            if pending[0] == event.time:
                return                         # auto-repeat: drop the release and this press
            self._tracker.key_up(code, self._sink)    # a real release, then a new press
        action = KEY_NAME_ACTIONS.get(event.keysym.lower())
        if action is not None:
            self._tracker.key_down(code, action, self._sink)

    def _on_key_release(self, event):
        if event.keycode in self._tracker.held_keys():
            self._pending_release[event.keycode] = (event.time, time.perf_counter())

    def _flush_releases(self, now: float) -> None:
        for code, (_, wall) in list(self._pending_release.items()):
            if now - wall >= AUTO_REPEAT_GRACE:
                del self._pending_release[code]
                self._tracker.key_up(code, self._sink)

    def poll(self, sink) -> None:
        if self.closed:
            return
        self._sink = sink
        try:
            self.root.update()
        except self._tk.TclError:              # the window was destroyed
            self.closed = True
            sink.request_close()
            return
        self._flush_releases(time.perf_counter())

    # -- drawing --

    @property
    def window_size(self) -> tuple[int, int]:
        return self._canvas_size

    @property
    def fullscreen(self) -> bool:
        return self._fullscreen

    def set_fullscreen(self, on: bool) -> None:
        try:
            self.root.attributes("-fullscreen", bool(on))
            self._fullscreen = bool(on)
        except self._tk.TclError:
            pass
        self.needs_redraw = True

    def present(self, frame, blocks=()) -> None:
        if self.closed:
            return
        frame = np.asarray(frame)
        if frame.shape != (self.frame_h, self.frame_w, 3) or frame.dtype != np.uint8:
            raise ValueError(f"frame must be uint8 ({self.frame_h}, {self.frame_w}, 3), got "
                             f"{frame.dtype} {frame.shape}")
        x, y, w, h = fit_rect(self.frame_w, self.frame_h, *self._canvas_size)
        if (w, h) != self._photo_size:
            self._photo = self._ImageTk.PhotoImage("RGB", (w, h))
            self._photo_size = (w, h)
            self.canvas.itemconfigure(self._image_item, image=self._photo)
        if (x, y, w, h) != self._rect:
            self.canvas.coords(self._image_item, x, y)
            self._rect = (x, y, w, h)
            self._shown.clear()
        image = self._Image.fromarray(np.ascontiguousarray(frame), "RGB")
        if (w, h) != (self.frame_w, self.frame_h):
            image = image.resize((w, h), self._resample)
        self._photo.paste(image)
        self._update_text(blocks)
        try:
            self.root.update_idletasks()
        except self._tk.TclError:
            self.closed = True
        self.needs_redraw = False

    def _font(self, pixel_height: int):
        font = self._fonts.get(pixel_height)
        if font is None:
            font = (FONT_FAMILY, -max(1, round(pixel_height * 0.8)))   # negative: pixels
            self._fonts[pixel_height] = font
        return font

    def _update_text(self, blocks) -> None:
        from game.overlay import ANCHOR_CENTER, SHADOW_COLOUR, block_layout
        canvas = self.canvas
        wanted = {b.key: b for b in blocks}
        for key in list(self._shown):
            if key not in wanted:
                for shadow, item in self._texts.get(key, ()):
                    canvas.itemconfigure(shadow, state="hidden")
                    canvas.itemconfigure(item, state="hidden")
                del self._shown[key]
        x0, y0, pw, ph = self._rect
        shadow_colour = "#%02x%02x%02x" % SHADOW_COLOUR
        for key, block in wanted.items():
            if self._shown.get(key) == block:
                continue
            items = self._texts.setdefault(key, [])
            while len(items) < len(block.lines):
                items.append((canvas.create_text(0, 0, text="", fill=shadow_colour),
                              canvas.create_text(0, 0, text="")))
            centred = block.anchor == ANCHOR_CENTER
            layout = block_layout(block, pw, ph)
            for i, (shadow, item) in enumerate(items):
                if i >= len(block.lines):
                    canvas.itemconfigure(shadow, state="hidden")
                    canvas.itemconfigure(item, state="hidden")
                    continue
                x, y, h = layout[i]
                off = max(1, h // 12)
                anchor = "n" if centred else "nw"
                font = self._font(h)
                colour = "#%02x%02x%02x" % block.line_colour(i)
                for it, d, fill in ((shadow, off, shadow_colour), (item, 0, colour)):
                    canvas.coords(it, x0 + x + d, y0 + y + d)
                    canvas.itemconfigure(it, text=block.lines[i], anchor=anchor, font=font,
                                         fill=fill, state="normal")
            self._shown[key] = block

    def close(self) -> None:
        if getattr(self, "root", None) is not None:
            try:
                self.root.destroy()
            except Exception:
                pass
            self.root = None
        self.closed = True
