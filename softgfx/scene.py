"""A scene: the commands of one frame into one framebuffer (clears and draws, in order), recorded
by the application and run by `Pipeline.execute`, as llvmpipe's scene is the one hand-off
between its setup and its rasterizer.

    scene = Scene()                      # once; `reset` it at the start of each frame
    scene.label("main")                  # the profiler section of the commands that follow
    scene.clear(color=(0, 0, 0, 1), depth=1.0)
    scene.draw(program, mesh, {"mvp": mvp}, {"image": texture}, state)
    scene.clear_depth(1.0)
    damage = pipe.execute(fb, scene)

Recording only stores references into slots kept from frame to frame (nothing is validated or
computed until `execute`), so a recorded frame costs a few stores per draw. What the pipeline does
with the scene (incremental or not) gives the same pixels as making the same calls one by one.
"""
from __future__ import annotations

DRAW, CLEAR, LABEL = 0, 1, 2


class Command:
    """One recorded command; `kind` tells which fields hold it (the others are left as they were)."""

    __slots__ = ("kind", "program", "mesh", "uniforms", "textures", "state", "color", "depth", "name")

    def __init__(self):
        self.kind = LABEL
        self.program = self.mesh = self.uniforms = self.textures = self.state = None
        self.color = self.depth = None
        self.name = ""


class Scene:
    """The commands of one frame into one framebuffer, in the order they run."""

    def __init__(self):
        self._slots: list[Command] = []
        self.count = 0

    def reset(self) -> None:
        """Forget the recorded commands (their slots are kept for the next recording)."""
        self.count = 0

    @property
    def commands(self) -> list[Command]:
        return self._slots[:self.count]

    def _next(self, kind: int) -> Command:
        if self.count == len(self._slots):
            self._slots.append(Command())
        c = self._slots[self.count]
        self.count += 1
        c.kind = kind
        return c

    def draw(self, program, mesh, uniforms: dict | None = None, textures: dict | None = None,
             state=None) -> None:
        """Draw `mesh` with `program` (as `Pipeline.draw`; `state` None: `pipeline.OPAQUE`)."""
        c = self._next(DRAW)
        c.program, c.mesh, c.uniforms, c.textures, c.state = program, mesh, uniforms, textures, state

    def clear(self, color=(0.0, 0.0, 0.0, 0.0), depth: float | None = 1.0) -> None:
        """Clear every colour target to `color` (unless None) and the depth to `depth` (unless None)."""
        c = self._next(CLEAR)
        c.color, c.depth = color, depth

    def clear_depth(self, value: float = 1.0) -> None:
        self.clear(None, value)

    def label(self, name: str) -> None:
        """Time the commands that follow under the profiler section `name` (pixels do not depend on it)."""
        c = self._next(LABEL)
        c.name = name
