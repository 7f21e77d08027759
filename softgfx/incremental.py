"""What an incremental pipeline keeps of the frames it executes into one framebuffer.

`Pipeline.execute` of an incremental pipeline redraws only where the frame can differ from the
last one executed into the same framebuffer (softgfx.damage), and starts a frame that opens with a
layer (a full clear, draws of static inputs, then a depth clear: the original's sky) from that
layer's picture, rendered once. Each framebuffer holds its `FrameHistory` (`fb.history`).

The history is only trusted while the targets hold what the last execute left: any other write
(a draw or clear outside `execute`, taking a target's `data`) is seen in the targets' write counts
and makes the next frame all damage.
"""
from __future__ import annotations

import numpy as np

from .damage import DamageTracker, DepthChanges
from .targets import ColorTarget, DepthTarget, Framebuffer


class FrameHistory:
    def __init__(self, fb: Framebuffer):
        self.damage = DamageTracker(fb.block_rows, fb.block_cols)
        self.writes = None        # the targets' write counts when the last execute ended
        self.layer_key = None     # the commands of the kept layer ...
        self.layer = None         # ... and its colour images (read-only)
        self.seen: dict = {}      # per DepthChanges read by this frame's draws: its `updates` then
        self._seen_before: dict = {}
        self._depth_writes = -1

    def begin(self, fb: Framebuffer) -> None:
        """Before a frame runs: forget the last one if the targets changed behind our back; keep a
        sampled depth target's changes from now on."""
        writes = tuple(t.writes for t in fb.targets())
        if writes != self.writes:
            self.damage.reset()
        self._seen_before, self.seen = self.seen, {}
        depth = fb.depth
        if depth is not None and depth._views and depth.changes is None:
            depth.changes = DepthChanges(depth)
        self._depth_writes = depth.writes if depth is not None else -1

    def end(self, fb: Framebuffer, scissor) -> None:
        """After a frame ran under `scissor`: note where a sampled depth target changed."""
        depth = fb.depth
        if depth is not None and depth.changes is not None:
            # (the frame wrote nothing outside the scissor, unless another write came between frames)
            clean = depth.changes.writes_after == self._depth_writes
            depth.changes.update(within=scissor if clean else None)
        self.writes = tuple(t.writes for t in fb.targets())

    def texture_changes(self, texture) -> np.ndarray | None:
        """The blocks of a dynamic texture that changed since this framebuffer's last frame read it,
        or None when that is not known (then anything may have changed)."""
        source = texture.source
        changes = source.changes if source is not None else None
        if changes is None:
            return None
        last = self._seen_before.get(changes)
        self.seen[changes] = changes.updates
        if last is None or changes.updates != last + 1 or source.writes != changes.writes_after:
            return None
        return changes.changed

    def layer_images(self, key, render) -> tuple:
        """The colour images of the layer made by the commands `key` (`render()` on first use)."""
        if key != self.layer_key:
            images = render()
            for image in images:
                image.flags.writeable = False   # (so that clearing to it again copies only what changed)
            self.layer_key, self.layer = key, images
        return self.layer


def layer_framebuffer(fb: Framebuffer) -> Framebuffer:
    """A framebuffer like `fb` (targets of its size) to render a layer into."""
    return Framebuffer([ColorTarget(fb.width, fb.height, "layer") for _ in fb.colors],
                       DepthTarget(fb.width, fb.height, "layer depth") if fb.depth is not None else None)
