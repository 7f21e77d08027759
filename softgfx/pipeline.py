"""The programmable pipeline: programs, meshes, draw state, and `Pipeline.draw`, top to bottom.

A draw runs: vertex kernel -> primitive assembly and setup (setup.py) -> binning (binning.py) ->
tile rasterization (raster.py) -> fragment kernel (interpolation, interpolate.py, then shading) ->
output merge (merge.py).

Opaque draws (no blending, depth test LESS/LEQUAL with depth writes, a program that never discards)
are deferred: they are queued on the framebuffer and, at the next flush, rasterized together into a
visibility buffer so that each visible pixel is shaded exactly once, by its own draw's program. The
result is identical to drawing them one by one. Any other draw first flushes the queue and then runs
immediately, shading every fragment that passes the depth test and merging them in submission order.

A program is a pair of module-level numba kernels (so numba's disk cache keeps them between runs),
which softgfx.shader writes around a per-vertex and a per-fragment function (or a program supplies
its own, with this interface):

    vertex(attributes (N, A) f32, uniforms (U,) f32, clip_out (N, 4) f32, varyings_out (N, V) f32)
    fragment(fragments (tuple), uniforms (U,) f32, texels (tuple of 1-D f32), infos (tuple of 1-D f64),
             outputs (tuple of (F, 4) f32), keep (F,) u1)

`fragments` is (fx, fy, ftri, first, count, the screen triangles' x, y, z, inv_w, area, weights and
source, the mesh's indices, the vertex stage's varyings, uv_slot): F fragments at pixels (fx, fy)
of screen triangles ftri, which the kernel interpolates itself (softgfx.interpolate:
`plane_arrays`, `triangle_planes`, then `interpolated` gives frag_coord, varyings and uv
derivatives), so that no (F x V) array goes through memory between two kernels.

`outputs` holds one array per colour target bound, at most `Program.outputs`: a kernel writes
`outputs[k]` only for k < len(outputs), and there every channel of every fragment it keeps (the
arrays come uncleared; what a discarded fragment leaves is never read). The kernels softgfx.shader
writes store every channel of every fragment.

`uniforms` is the flat float32 array packed by `Program.pack_uniforms` (matrices row-major:
M[r, c] = u[offset + 4 r + c]); textures are passed in the order of `Program.textures`.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
from numba import config as numba_config

from . import binning, merge, raster, setup, shade_cache
from .blocks import BLOCK_SHIFT
from .damage import mark_box
from .incremental import FrameHistory, layer_framebuffer
from .scene import CLEAR, DRAW, Scene
from .mesh import MeshData
from .profiler import NullProfiler, Profiler
from .shade_cache import FragmentStages
from .targets import Framebuffer, note_drawn
from .texture import Texture
from .work_order import spread_stride

# The attribute layout of meshes made from MeshData.
ATTR_POSITION, ATTR_NORMAL, ATTR_UV, ATTR_TANGENT = 0, 3, 6, 8
ATTR_WIDTH = 12

DEPTH_FUNCS = {"always": raster.DEPTH_ALWAYS, "less": raster.DEPTH_LESS, "lequal": raster.DEPTH_LEQUAL,
               "never": raster.DEPTH_NEVER}
BLEND_MODES = {"none": merge.BLEND_NONE, "alpha": merge.BLEND_ALPHA, "add": merge.BLEND_ADD}
CULL_MODES = {"none": setup.CULL_NONE, "back": setup.CULL_BACK, "front": setup.CULL_FRONT}


@dataclass(frozen=True)
class DrawState:
    """Fixed-function state of a draw (GL names: glDepthFunc, glDepthMask, glColorMask, glBlendFunc)."""

    depth_test: str = "lequal"   # 'always' (test off), 'less', 'lequal', 'never'
    depth_write: bool = True
    color_write: tuple = (True, True, True, True)
    blend: str = "none"          # 'none', 'alpha' (SRC_ALPHA, ONE_MINUS_SRC_ALPHA), 'add' (ONE, ONE)
    cull: str = "back"           # 'back', 'front', 'none'

    def __post_init__(self):
        for value, table, what in ((self.depth_test, DEPTH_FUNCS, "depth_test"), (self.blend, BLEND_MODES, "blend"),
                                   (self.cull, CULL_MODES, "cull")):
            if value not in table:
                raise ValueError(f"DrawState.{what} must be one of {sorted(table)}, got {value!r}")
        if len(self.color_write) != 4:
            raise ValueError("DrawState.color_write must have 4 booleans (r, g, b, a)")
        # The merge kernels' argument, made once (writeable: numba compiles read-only arrays apart).
        object.__setattr__(self, "write_mask", np.array([bool(c) for c in self.color_write], np.bool_))


OPAQUE = DrawState()
TRANSPARENT = DrawState(depth_write=False, blend="alpha")

_SERIALS = itertools.count(1)
_COUNTER_NAMES = {n: "triangles_" + n for n in ("submitted", "clipped", "culled", "rasterized")}  # programs and meshes are told apart by serial (ids get reused)


def _scissor_holds(fb: Framebuffer, box) -> bool:
    """True if fb's scissor leaves every pixel of box (x0, y0, x1, y1) to draw."""
    if fb.scissor is None:
        return True
    x0, y0, x1, y1 = box
    if x1 <= x0 or y1 <= y0:
        return True
    return bool(fb.scissor[y0 >> BLOCK_SHIFT:((y1 - 1) >> BLOCK_SHIFT) + 1,
                           x0 >> BLOCK_SHIFT:((x1 - 1) >> BLOCK_SHIFT) + 1].all())


def _union_box(boxes) -> tuple:
    """The smallest box (x0, y0, x1, y1) holding every non-empty box of `boxes` ((0, 0, 0, 0) if none)."""
    x0 = y0 = 1 << 62
    x1 = y1 = 0
    for bx0, by0, bx1, by1 in boxes:
        if bx1 > bx0 and by1 > by0:
            x0, y0, x1, y1 = min(x0, bx0), min(y0, by0), max(x1, bx1), max(y1, by1)
    return (x0, y0, x1, y1) if x1 else (0, 0, 0, 0)


def _scissor_args(fb: Framebuffer) -> tuple:
    """(mask, scissored) for the raster kernels."""
    return (raster.NO_SCISSOR, False) if fb.scissor is None else (fb.scissor, True)


def _clear_command(fb: Framebuffer, color, depth) -> tuple:
    """A recorded clear as (color tuple or None, depth float or None), checked against fb."""
    if color is not None:
        rgba = tuple(float(v) for v in np.asarray(color, np.float64).reshape(-1))
        if len(rgba) != 4:
            raise ValueError(f"scene clear: the colour must have 4 components, got {color!r}")
        color = rgba
    if depth is not None:
        depth = float(depth)
        if fb.depth is None and color is None:
            raise ValueError("scene clear: the depth is cleared, the framebuffer has no depth target")
    return (color, depth)




def _layer_length(commands: list) -> int:
    """How many commands open the frame with a layer: a clear of colour and depth, at least one
    draw reading no dynamic texture, then a depth-only clear (labels may come between); 0: none."""
    k, n = 0, len(commands)
    while k < n and type(commands[k]) is str:
        k += 1
    if k == n or type(commands[k]) is not tuple or commands[k][0] is None or commands[k][1] is None:
        return 0
    k += 1
    draws = 0
    while k < n and type(commands[k]) is not tuple:
        c = commands[k]
        if type(c) is not str:
            if any(t.dynamic for t in c.textures):
                return 0
            draws += 1
        k += 1
    if k == n or not draws or commands[k][0] is not None or commands[k][1] is None:
        return 0
    return k + 1


class Program:
    """A vertex kernel, an optional fragment kernel (None: depth only) and their interface sizes."""

    def __init__(self, name: str, vertex, fragment, *, varyings: int, uniforms=(), textures=(),
                 outputs: int = 1, uv_slot: int = -1, discards: bool = False, attributes: int = ATTR_WIDTH,
                 stages: FragmentStages | None = None):
        self.name = name
        self.section = "fragment:" + name   # the profiler section of its fragment stage
        self.serial = next(_SERIALS)
        self.vertex = vertex
        self.fragment = fragment
        self.varyings = int(varyings)
        self.textures = tuple(textures)
        self.outputs = int(outputs) if fragment is not None else 0
        self.uv_slot = int(uv_slot)
        self.discards = bool(discards)
        self.attributes = int(attributes)
        if self.varyings < 0 or not (-1 <= self.uv_slot <= self.varyings - 2 or self.uv_slot == -1):
            raise ValueError(f"program {name}: uv_slot {uv_slot} must be -1 or leave room for 2 varyings")
        if stages is not None:
            if not isinstance(stages, FragmentStages) or fragment is None:
                raise TypeError(f"program {name}: stages must be a softgfx.shade_cache.FragmentStages "
                                f"beside a fragment kernel")
            if stages.width < 1 or not set(stages.resolve_textures) <= set(self.textures):
                raise ValueError(f"program {name}: stages need width >= 1 and resolve_textures among {self.textures}")
        self.stages = stages
        self.uniform_layout: dict[str, tuple[int, int]] = {}
        offset = 0
        for uname, size in uniforms:
            self.uniform_layout[uname] = (offset, int(size))
            offset += int(size)
        self.uniform_size = offset
        self._uniform_sizes = tuple((uname, size) for uname, (_, size) in self.uniform_layout.items())

    def pack_uniforms(self, values: dict) -> np.ndarray:
        """The flat float32 uniform array; every declared uniform must be given, with the right size.

        Each value is taken as float64 and rounded once to float32, in declaration order (which is
        the order of the offsets). The usual values (Python floats, tuples of numbers, numeric
        arrays) are gathered into one list of Python floats and converted in one call; anything
        else, and any value that does not convert, goes through `_pack_each`, which names the
        uniform at fault."""
        layout = self.uniform_layout
        if values.keys() != layout.keys():
            missing = set(layout) - set(values)
            if missing:
                raise ValueError(f"program {self.name}: missing uniforms {sorted(missing)}")
            raise ValueError(f"program {self.name}: unknown uniforms {sorted(set(values) - set(layout))}; "
                             f"it declares {sorted(layout)}")
        if not self.uniform_size:
            return np.zeros(1, np.float32)
        flat: list = []
        for uname, size in self._uniform_sizes:
            v = values[uname]
            t = type(v)
            if t is float:
                if size != 1:
                    return self._pack_each(values)
                flat.append(v)
            elif t is tuple:
                if len(v) != size:
                    return self._pack_each(values)
                flat += v
            elif t is np.ndarray and v.size == size and v.dtype.kind in "fiu":
                flat += v.ravel().tolist()
            else:
                return self._pack_each(values)
        try:
            packed = np.array(flat, dtype=np.float64)
        except (TypeError, ValueError):
            return self._pack_each(values)
        if packed.shape != (self.uniform_size,):   # (a tuple held a sequence)
            return self._pack_each(values)
        return packed.astype(np.float32)

    def _pack_each(self, values: dict) -> np.ndarray:
        """`pack_uniforms` one uniform at a time, with an error naming a uniform of the wrong size."""
        flat = np.empty(self.uniform_size, np.float64)
        for uname, (offset, size) in self.uniform_layout.items():
            a = np.asarray(values[uname], dtype=np.float64)
            if a.size != size:
                raise ValueError(f"program {self.name}: uniform {uname!r} needs {size} floats, got {a.size}")
            flat[offset:offset + size] = a.reshape(-1)
        return flat.astype(np.float32)

    def __repr__(self) -> str:
        return f"Program({self.name!r}, varyings={self.varyings}, outputs={self.outputs})"


class Mesh:
    """Vertex attributes (N, A) float32 and triangle indices (M, 3) int32, validated once.

    A mesh is immutable (its arrays are read-only copies): the shade cache recognises a repeated
    draw by its mesh. Make a new Mesh for new vertices.
    """

    def __init__(self, attributes: np.ndarray, indices: np.ndarray, name: str = "mesh"):
        a = np.asarray(attributes)
        i = np.asarray(indices)
        if a.dtype != np.float32:
            raise TypeError(f"mesh {name}: attributes must be float32, got {a.dtype}")
        if a.ndim != 2 or a.shape[1] < 1:
            raise ValueError(f"mesh {name}: attributes must have shape (N, A), got {a.shape}")
        if not np.issubdtype(i.dtype, np.integer):
            raise TypeError(f"mesh {name}: indices must be integers, got {i.dtype}")
        if i.ndim != 2 or i.shape[1] != 3:
            if i.ndim == 1 and i.size % 3 == 0:
                i = i.reshape(-1, 3)
            else:
                raise ValueError(f"mesh {name}: indices must have shape (M, 3), got {i.shape}")
        if i.size and (i.min() < 0 or i.max() >= a.shape[0]):
            raise ValueError(f"mesh {name}: indices must lie in [0, {a.shape[0]}), got [{i.min()}, {i.max()}]")
        self.name = name
        self.serial = next(_SERIALS)
        self.attributes = np.array(a, dtype=np.float32, order="C")
        self.indices = np.array(i, dtype=np.int32, order="C")
        self.attributes.flags.writeable = False
        self.indices.flags.writeable = False

    @classmethod
    def from_meshdata(cls, md: MeshData, name: str = "mesh") -> "Mesh":
        attrs = np.concatenate([md.positions, md.normals, md.uvs, md.tangents], axis=1)
        return cls(attrs.astype(np.float32), md.indices, name)

    @property
    def triangle_count(self) -> int:
        return self.indices.shape[0]


@dataclass(eq=False, slots=True)
class _Draw:
    program: Program
    mesh: Mesh
    uniforms: np.ndarray
    textures: tuple
    state: DrawState
    texels: tuple = ()
    infos: tuple = ()
    varyings: np.ndarray = None
    size: tuple = None
    _tris: setup.ScreenTris = None
    _box: tuple = None
    _batch: "_SetupBatch" = None

    @property
    def tris(self) -> setup.ScreenTris:
        """The draw's screen triangles (set up, with the rest of its batch, on first use)."""
        if self._tris is None:
            self._batch.run()
        return self._tris

    @property
    def box(self) -> tuple:
        """(x0, y0, x1, y1), end-exclusive: the pixels the draw can write (empty: x1 <= x0)."""
        if self._box is None:
            self._batch.run()
        return self._box

    @property
    def signature(self) -> tuple:
        """Everything the draw's pixels depend on but the contents of dynamic textures, which it
        names (by object) instead: two draws with equal signatures draw the same pixels the same way
        while those textures hold the same texels."""
        textures = tuple(("dynamic", id(t)) if t.dynamic else t.serial for t in self.textures)
        return (self.program.serial, self.mesh.serial, self.uniforms.tobytes(), textures, self.state, self.size)


PreparedDraw = _Draw   # what Pipeline.prepare returns and Pipeline.submit takes


class _VisibleBatch:
    """Deferred opaque draws rasterized into one visibility buffer and not shaded yet: those of a
    flush, or of several runs of draws with depth clears between them (Pipeline._run_clear)."""

    __slots__ = ("vis", "shading", "draws", "counts", "boxes", "runs")

    def __init__(self, vis: np.ndarray, shading: bool):
        self.vis = vis            # per pixel: the visible triangle's index in the draws' joined triangles, or -1
        self.shading = shading    # False: nothing is shaded (vis is not written)
        self.draws: list = []
        self.counts: list = []    # triangles per draw
        self.boxes: list = []     # the pixel box of each rasterized run
        self.runs: list = []      # the joined screen triangles of each rasterized run


class _SetupBatch:
    """Draws prepared for one framebuffer size whose setup waits until one of them is needed; then
    all of them are set up in one kernel call (setup.setup_batch), which is parallel when the batch
    is large enough although each draw alone is small. Each draw gets the same triangles as if it
    had been set up alone; consecutive draws of a batch keep them in consecutive rows."""

    MAX_TRIANGLES = 1 << 18   # a batch this large is set up at once

    def __init__(self, pipeline: "Pipeline", width: int, height: int):
        self.pipeline, self.width, self.height = pipeline, width, height
        self.draws: list[_Draw] = []
        self.triangles = 0
        # The clip-space positions of every draw of the batch, one after the other: the vertex
        # kernels write into it (an array kept by the pipeline from batch to batch).
        self.clip = pipeline._spare_clips.pop((width, height), None)
        if self.clip is None:
            self.clip = np.empty((4096, 4), np.float32)
        self.vertices = 0

    def reserve(self, n: int) -> np.ndarray:
        """Room for the clip positions of n more vertices (rows of `clip`)."""
        start, end = self.vertices, self.vertices + n
        if end > self.clip.shape[0]:
            grown = np.empty((max(end, 2 * self.clip.shape[0]), 4), np.float32)
            grown[:start] = self.clip[:start]
            self.clip = grown
        self.vertices = end
        return self.clip[start:end]

    def add(self, draw: _Draw) -> None:
        draw._batch = self
        self.draws.append(draw)
        self.triangles += draw.mesh.indices.shape[0]

    def run(self) -> None:
        if not self.draws:
            return
        pipe = self.pipeline
        size = (self.width, self.height)
        if pipe._open_batches.get(size) is self:
            del pipe._open_batches[size]
        draws, self.draws, self.triangles = self.draws, [], 0
        with pipe.profiler.section("setup"):
            indices, first, vfirst = pipe._joined_indices([d.mesh for d in draws])
            culls = np.array([CULL_MODES[d.state.cull] for d in draws], np.int64)
            tris, _, out_first, hist, boxes = setup.setup_batch(self.clip[:self.vertices], indices, first, vfirst,
                                                                culls, self.width, self.height)
        pipe._spare_clips[size] = self.clip
        self.clip, self.vertices = None, 0
        starts = out_first.tolist()
        for k, (d, box) in enumerate(zip(draws, boxes.tolist())):
            d._tris = tris.view(starts[k], starts[k + 1]) if len(draws) > 1 else tris
            d._box = tuple(box)
            d._batch = None
        pipe._count_setup(int(first[-1]), hist)


@dataclass
class DrawStats:
    """Work counts of the draws made since the last reset (the profiler's counters mirror them)."""

    submitted: int = 0
    culled: int = 0
    clipped: int = 0
    invalid: int = 0
    outside: int = 0
    empty: int = 0
    rasterized: int = 0
    fragments_passed: int = 0
    pixels_shaded: int = 0
    pixels_cached: int = 0
    draws: int = 0
    extra: dict = field(default_factory=dict)


class Pipeline:
    """Runs draws and recorded scenes. `tile_size` is the binning tile edge in pixels (any value
    gives identical pictures). `incremental` keeps what does not change from frame to frame (the
    picture is the same bits either way): the shade cache of repeated draws (shade_cache.py), and
    for scenes the damage, the opening layer and a sampled depth target's changes (incremental.py)."""

    def __init__(self, tile_size: int = 64, profiler: Profiler | None = None, incremental: bool = True,
                 lanes: int | None = None):
        if not isinstance(tile_size, (int, np.integer)) or not (4 <= tile_size <= 4096):
            raise ValueError(f"tile_size must be an integer in 4..4096, got {tile_size!r}")
        if lanes is None:
            lanes = numba_config.NUMBA_NUM_THREADS
        if not isinstance(lanes, (int, np.integer)) or not (1 <= lanes <= 4096):
            raise ValueError(f"lanes must be an integer in 1..4096, got {lanes!r}")
        self.tile_size = int(tile_size)
        # How many lanes the parallel tile kernels deal their tiles to (raster.heaviest_first):
        # by default the most threads numba runs (NUMBA_NUM_THREADS; numba.set_num_threads can
        # only lower the count, and a lane more than there are threads costs nothing). Read once:
        # numba.get_num_threads() costs about a microsecond a call. Any count draws the same bytes.
        self.lanes = int(lanes)
        self.profiler = profiler if profiler is not None else NullProfiler()
        self.incremental = bool(incremental)
        self.stats = DrawStats()
        self._open_batches: dict[tuple, _SetupBatch] = {}   # per framebuffer size: the draws still to set up
        self._spare_clips: dict[tuple, np.ndarray] = {}     # per size: a batch's clip array, for the next
        self._joined: dict[tuple, tuple] = {}               # mesh serials -> their joined indices (_joined_indices)

    # ------------------------------------------------------------------ the public entry points

    def draw(self, fb: Framebuffer, program: Program, mesh: Mesh, uniforms: dict | None = None,
             textures: dict | None = None, state: DrawState = OPAQUE) -> None:
        """Draw `mesh` with `program` into `fb` (validated here, before any kernel runs)."""
        self.submit(fb, self.prepare(fb, program, mesh, uniforms, textures, state))

    def prepare(self, fb: Framebuffer, program: Program, mesh: Mesh, uniforms: dict | None = None,
                textures: dict | None = None, state: DrawState = OPAQUE) -> "PreparedDraw":
        """The first half of `draw`: validate, run the vertex kernel and set the triangles up for
        `fb`'s size. Nothing is drawn until `submit`; meanwhile the draw's `box` and `signature`
        tell where it can draw and whether it is the same as another (softgfx.damage).

        The setup itself waits until the draw's triangles or box are first needed, and then runs
        for every draw prepared for that size since the last setup, in one call (_SetupBatch)."""
        draw = self._validate(fb, program, mesh, uniforms or {}, textures or {}, state)
        draw.size = (fb.width, fb.height)
        batch = self._open_batches.get(draw.size)
        if batch is None:
            batch = self._open_batches[draw.size] = _SetupBatch(self, fb.width, fb.height)
        n = mesh.attributes.shape[0]
        with self.profiler.section("vertex"):
            clip = batch.reserve(n)
            try:
                draw.varyings = self._run_vertex(draw, clip)
            except BaseException:
                batch.vertices -= n   # (the batch's vertices stay those of its draws, in order)
                raise
        batch.add(draw)
        if batch.triangles >= _SetupBatch.MAX_TRIANGLES:   # (draws prepared and never used cannot pile up)
            batch.run()
        return draw

    def submit(self, fb: Framebuffer, draw: "PreparedDraw") -> None:
        """The second half of `draw`: run (or defer) a prepared draw into `fb`."""
        if not isinstance(draw, PreparedDraw) or (draw._tris is None and draw._batch is None):
            raise TypeError(f"submit: expected a draw from Pipeline.prepare, got {type(draw).__name__}")
        if draw.size != (fb.width, fb.height):
            raise ValueError(f"submit: the draw was prepared for {draw.size[0]}x{draw.size[1]}, "
                             f"the framebuffer is {fb.width}x{fb.height}")
        state = draw.state
        if self._deferrable(draw):
            if fb.pending and fb.pending[0].state.depth_test != state.depth_test:
                self._raster_pending(fb)   # (one raster call has one depth function)
            fb.pending.append(draw)
            fb.mark_pending(self.finish)
        else:
            self.finish(fb)
            self._draw_forward(fb, draw)

    def execute(self, fb: Framebuffer, scene: Scene) -> np.ndarray | None:
        """Run a recorded scene into `fb`: the same pixels as making its calls one by one.

        Incremental: only the blocks that can differ from the last scene executed into `fb` are
        redrawn (under the scissor), and a scene that opens with a layer (a full clear, draws that
        read no dynamic texture, a depth clear) starts from that layer's picture, rendered once.
        Returns the blocks redrawn (a uint8 block mask, valid until the next execute into `fb`), or
        None: everything (not incremental)."""
        if not isinstance(fb, Framebuffer):
            raise TypeError(f"execute: fb must be a Framebuffer, got {type(fb).__name__}")
        if not isinstance(scene, Scene):
            raise TypeError(f"execute: scene must be a softgfx Scene, got {type(scene).__name__}")
        prof = self.profiler
        fb.scissor = None
        commands = []   # prepared draws, clears as (color, depth), labels as str
        with prof.section("prepare"):
            for c in scene.commands:
                if c.kind == DRAW:
                    commands.append(self.prepare(fb, c.program, c.mesh, c.uniforms, c.textures,
                                                 OPAQUE if c.state is None else c.state))
                elif c.kind == CLEAR:
                    commands.append(_clear_command(fb, c.color, c.depth))
                else:
                    commands.append(c.name)
            history = damage = None
            layer = 0
            if self.incremental:
                history = fb.history if fb.history is not None else FrameHistory(fb)
                fb.history = history
                history.begin(fb)
                damage = self._damage(fb, history, commands)
                layer = _layer_length(commands)
        fb.scissor = damage
        section = None
        try:
            for k, c in enumerate(commands):
                if type(c) is str:
                    if section is not None:
                        section.__exit__(None, None, None)
                    section = prof.section(c)
                    section.__enter__()
                elif k < layer - 1:
                    continue
                elif k == layer - 1:
                    self._clear_to_layer(fb, history, commands[:layer])
                elif type(c) is tuple:
                    self._run_clear(fb, *c)
                else:
                    self.submit(fb, c)
            self.finish(fb)
        finally:
            if section is not None:
                section.__exit__(None, None, None)
        if history is not None:
            history.end(fb, damage)
        fb.scissor = None
        return damage

    def _damage(self, fb: Framebuffer, history: FrameHistory, commands: list) -> np.ndarray:
        entries = []
        for c in commands:
            if type(c) is tuple:
                entries.append((c, None, None))
            elif type(c) is not str:
                entries.append((c.signature, c.box, c))

        def texture_damage(draw, mask):
            for t in draw.textures:
                if t.dynamic:
                    changed = history.texture_changes(t)
                    if changed is None:
                        mark_box(mask, draw.box)
                    else:
                        self._texture_damage(fb, draw, t, changed, mask)

        mask = history.damage.update(entries, texture_damage)
        if fb.colors:
            self.profiler.count("damaged_blocks", history.damage.damaged_blocks)
            self.profiler.count("screen_blocks", history.damage.blocks)
        return mask

    def _clear_to_layer(self, fb: Framebuffer, history: FrameHistory, prefix: list) -> None:
        """Run the layer `prefix` (clear, draws, depth clear) into fb by clearing to its picture."""
        key = tuple(c if type(c) is tuple else c.signature for c in prefix if type(c) is not str)

        def render():
            layer_fb = layer_framebuffer(fb)
            for c in prefix:
                if type(c) is tuple:
                    self._run_clear(layer_fb, *c)
                elif type(c) is not str:
                    self.submit(layer_fb, c)
            self.finish(layer_fb)
            return tuple(t.read_array().copy() for t in layer_fb.colors)

        images = history.layer_images(key, render)
        self._run_clear(fb, *prefix[-1])
        for target, image in zip(fb.colors, images):
            target.clear_to(image, fb.scissor)

    def finish(self, fb: Framebuffer) -> None:
        """Execute the deferred draws of `fb`; after this its targets hold every draw made so far."""
        if not fb.pending and fb.visible is None:
            return
        batch, fb.pending, fb.flush_pending = fb.pending, [], None
        for t in fb.targets():
            if fb in t._pending_framebuffers:
                t._pending_framebuffers.remove(fb)
        visible, fb.visible = fb.visible, None
        if batch:
            visible = self._raster_deferred(fb, batch, visible, more_to_come=False)
        if visible is not None:
            self._shade_visible(fb, visible)

    def _run_clear(self, fb: Framebuffer, color, depth) -> None:
        """A scene's clear. A depth-only clear does not end a batch of deferred draws: the draws
        so far are rasterized into its visibility buffer, the depth is cleared, and the draws that
        follow join the same buffer (a depth clear changes no colour, and shading reads only which
        triangle is visible), so the batch is still shaded once per pixel, only where visible.
        (A clear made through the framebuffer itself runs the deferred draws first.)"""
        if color is not None:
            fb.clear(color, depth)
        elif depth is not None:
            if fb.pending and fb.colors:
                self._raster_pending(fb)
                fb.depth.clear(depth, fb.scissor)
            else:
                fb.clear_depth(depth)

    def _raster_pending(self, fb: Framebuffer) -> None:
        """Rasterize the deferred draws of `fb` into its visibility buffer; more draws will join
        it before it is shaded (after a depth clear, or with another depth function)."""
        batch, fb.pending = fb.pending, []
        if fb in fb.depth._pending_framebuffers:   # (the depth holds those draws once rasterized)
            fb.depth._pending_framebuffers.remove(fb)
        fb.visible = self._raster_deferred(fb, batch, fb.visible, more_to_come=True)

    # ------------------------------------------------------------------------------- stages

    def _run_vertex(self, draw: _Draw, clip: np.ndarray) -> np.ndarray:
        """The varyings (n, V) of every vertex; their clip-space positions go to `clip` (n, 4)."""
        n = clip.shape[0]
        vary = np.zeros((n, max(draw.program.varyings, 1)), np.float32)
        if n:
            draw.program.vertex(draw.mesh.attributes, draw.uniforms, clip, vary)
        return vary

    def _joined_indices(self, meshes: list) -> tuple:
        """(indices of the meshes one after the other, where each mesh's triangles start (M + 1),
        where its vertices start (M + 1)); kept for the sets of meshes seen lately (meshes are
        immutable and their serials never reused)."""
        key = tuple(m.serial for m in meshes)
        joined = self._joined.get(key)
        if joined is None:
            first = np.zeros(len(meshes) + 1, np.int64)
            vfirst = np.zeros(len(meshes) + 1, np.int64)
            np.cumsum([m.indices.shape[0] for m in meshes], out=first[1:])
            np.cumsum([m.attributes.shape[0] for m in meshes], out=vfirst[1:])
            indices = meshes[0].indices if len(meshes) == 1 else np.concatenate([m.indices for m in meshes])
            if len(self._joined) >= 32:
                self._joined.clear()
            joined = self._joined[key] = (indices, first, vfirst)
        return joined

    def _deferrable(self, draw: _Draw) -> bool:
        st = draw.state
        return (st.blend == "none" and st.depth_write and st.depth_test in ("less", "lequal")
                and not draw.program.discards)

    def _bin(self, fb, tris):
        return binning.bin_triangles(tris, self.tile_size, fb.width, fb.height)

    def _raster_deferred(self, fb: Framebuffer, batch: list[_Draw], visible: "_VisibleBatch | None",
                         more_to_come: bool) -> "_VisibleBatch":
        """Rasterize deferred draws into the visibility buffer of `visible` (the draws rasterized
        since the last shading, or None: a new one). `more_to_come`: draws after a depth clear
        will join it, so a new buffer starts empty everywhere, not only in this batch's box."""
        prof = self.profiler
        parts = [d.tris for d in batch]
        tris = setup.ScreenTris.concatenate(parts) if len(parts) > 1 else parts[0]
        box = _union_box([d.box for d in batch])
        if visible is None:
            shading = bool(fb.colors) and (more_to_come or any(
                d.program.fragment is not None and any(d.state.color_write) for d in batch))
            visible = _VisibleBatch(np.empty((fb.height, fb.width) if shading else (1, 1), np.int32), shading)
            reset = (0, 0, fb.width, fb.height) if more_to_come else box
        else:
            reset = None
        base = sum(visible.counts)
        visible.draws += batch
        visible.counts += [p.count for p in parts]
        visible.boxes.append(box)
        visible.runs.append(tris)
        empties_all = more_to_come and reset is not None and visible.shading
        if tris.count == 0 and not empties_all:
            return visible   # (nothing to rasterize; a buffer that more draws will join is still emptied)
        with prof.section("binning"):
            offsets, lists, tiles_x, _ = self._bin(fb, tris)
        passed = np.zeros(offsets.shape[0] - 1, np.int64)
        scissor, scissored = _scissor_args(fb)
        vbox = reset if reset is not None else box
        with prof.section("raster"):
            raster.raster_visibility(offsets, lists, tiles_x, self.tile_size, fb.width, fb.height,
                                     tris.x, tris.y, tris.z, tris.area, tris.bias, tris.box,
                                     fb.depth.array_for_drawing(), DEPTH_FUNCS[batch[0].state.depth_test], True,
                                     visible.vis, visible.shading, reset is not None and visible.shading, base,
                                     passed, scissor, scissored, self.lanes, *vbox)
        note_drawn([fb.depth] + (fb.colors if visible.shading else []), tris.box)
        self._count("rasterized", tris.count)
        self._count("fragments_passed", int(passed.sum()))
        return visible

    def _shade_visible(self, fb: Framebuffer, visible: "_VisibleBatch") -> None:
        """Shade each pixel of the visibility buffer once, by the draw whose triangle is visible there."""
        prof = self.profiler
        batch, counts = visible.draws, visible.counts
        shading = [k for k, d in enumerate(batch) if d.program.fragment is not None and any(d.state.color_write)]
        if not visible.shading or not shading or sum(counts) == 0:
            return
        runs = visible.runs
        tris = setup.ScreenTris.concatenate(runs) if len(runs) > 1 else runs[0]
        first = list(itertools.accumulate(counts, initial=0))
        box = _union_box(visible.boxes)
        scissor, scissored = _scissor_args(fb)
        vis = visible.vis
        with prof.section("gather"):
            vis_draw = np.repeat(np.arange(len(batch), dtype=np.int32), counts)
            draw_ranges, fx, fy, ftri = raster.gather_visible(vis, vis_draw, len(batch), scissor, scissored,
                                                              spread_stride(max(box[3] - box[1], 1)), *box)
        for k in shading:
            a, b = int(draw_ranges[k]), int(draw_ranges[k + 1])
            if a == b:
                continue
            d = batch[k]
            if self._shade_cached(fb, d, fx[a:b], fy[a:b], ftri[a:b], first[k], tris):
                continue
            outs, keep = self._shade(fb, d, fx[a:b], fy[a:b], ftri[a:b], first[k], tris)
            if outs:
                with prof.section("merge"):
                    mask = d.state.write_mask
                    targets = tuple(t.array_for_drawing() for t in fb.colors[:len(outs)])
                    merge.write_visible(fx[a:b], fy[a:b], outs, keep, targets, mask)

    def _draw_forward(self, fb: Framebuffer, draw: _Draw) -> None:
        prof = self.profiler
        tris = draw.tris
        if tris.count == 0:
            return
        depth = fb.depth.array_for_drawing() if fb.depth is not None else np.ones((fb.height, fb.width), np.float32)
        func = DEPTH_FUNCS[draw.state.depth_test] if fb.depth is not None else raster.DEPTH_ALWAYS
        write = draw.state.depth_write and fb.depth is not None
        tile = self.tile_size
        scissor, scissored = _scissor_args(fb)
        threads = self.lanes
        with prof.section("raster"):   # (the kernel bins the draw's triangles itself)
            frag_offsets, fx, fy, ftri, fz = raster.raster_fragments(
                -(-fb.width // tile), -(-fb.height // tile), tile, fb.width, fb.height, tris.x, tris.y, tris.z,
                tris.area, tris.bias, tris.box, depth, func, write, scissor, scissored, threads,
                raster.ONE_PASS_MAX_FRAGMENTS)
            total = fx.shape[0]
        shades = total > 0 and draw.program.fragment is not None and any(draw.state.color_write)
        note_drawn(([fb.depth] if write else []) + (fb.colors if shades else []), tris.box)
        self._count("rasterized", tris.count)
        self._count("fragments_passed", total)
        if not shades:
            return
        outs, keep = self._shade(fb, draw, fx, fy, ftri, 0, tris)
        if not outs:
            return
        with prof.section("merge"):
            mask = draw.state.write_mask
            targets = tuple(t.array_for_drawing() for t in fb.colors[:len(outs)])
            merge.blend_ordered(frag_offsets, fx, fy, outs, keep, targets, mask, BLEND_MODES[draw.state.blend],
                                threads)

    @staticmethod
    def _fragments(d: _Draw, fx, fy, ftri, tri_offset, tris) -> tuple:
        """The fragments (fx, fy, ftri) of draw d with what interpolating them takes: the
        `fragments` argument of fragment kernels (see the module docstring)."""
        return (fx, fy, ftri, tri_offset, d.tris.count, tris.x, tris.y, tris.z, tris.inv_w, tris.area, tris.weights,
                tris.source, d.mesh.indices, d.varyings, d.program.uv_slot)

    def _outputs(self, fb, p: Program, n: int):
        # One output array per bound colour target, up to the program's outputs (as GL drops writes
        # to draw buffers that are not bound); kernels look at len(outputs).
        # (One allocation for all of them: its rows are C-contiguous (n, 4) arrays.) Not cleared:
        # the kernel writes every value that is read (see the module docstring), and clearing
        # them was a serial pass over (fragments x 16 bytes) per target before each fragment kernel.
        k = min(p.outputs, len(fb.colors))
        return tuple(np.empty((k, n, 4), np.float32)) if k else ()

    def _shade(self, fb, d: _Draw, fx, fy, ftri, tri_offset, tris):
        """Run the fragment kernel (which interpolates); returns (outputs, keep)."""
        prof = self.profiler
        n = fx.shape[0]
        p = d.program
        with prof.section("fragment"), prof.section(p.section):
            outs = self._outputs(fb, p, n)
            keep = np.empty(n, np.uint8)
            keep.fill(1)   # (np.ones costs twice as much)
            p.fragment(self._fragments(d, fx, fy, ftri, tri_offset, tris), d.uniforms, d.texels, d.infos, outs, keep)
        self._count("pixels_shaded", n)
        return outs, keep

    def _shade_cached(self, fb, d: _Draw, fx, fy, ftri, tri_offset, tris) -> bool:
        """Shade the visible fragments of an opaque draw through the shade cache, straight into the
        targets, when the same draw was made before (see shade_cache.py): only the pixels it has
        not kept are shaded. False (nothing done) when the draw is not cached."""
        p = d.program
        n_out = min(p.outputs, len(fb.colors))
        if not (self.incremental and n_out and all(d.state.color_write)):
            return False
        key = self._cache_key(d, n_out)
        if key is None:
            return False
        channels = [p.stages.width] if p.stages is not None else [4] * n_out
        entry = fb.shade_cache.lookup(key, fb.height, fb.width, channels)
        if entry is None:
            return False
        prof = self.profiler
        n = fx.shape[0]
        with prof.section("shade cache"):
            misses = np.empty(n, np.int64)
            m = shade_cache.find_misses(fx, fy, entry.valid, misses)
        if m:
            idx = misses[:m]
            mfx, mfy, mtri = fx[idx], fy[idx], ftri[idx]
            if p.stages is None:
                outs, _ = self._shade(fb, d, mfx, mfy, mtri, tri_offset, tris)
                with prof.section("shade cache"):
                    for out, kept in zip(outs, entry.values):
                        shade_cache.store(mfx, mfy, out, kept, entry.valid)
            else:
                with prof.section("fragment"), prof.section(p.section):
                    prepared = np.empty((m, p.stages.width), np.float32)
                    p.stages.prepare(self._fragments(d, mfx, mfy, mtri, tri_offset, tris), d.uniforms, d.texels,
                                     d.infos, prepared)
                with prof.section("shade cache"):
                    shade_cache.store(mfx, mfy, prepared, entry.values[0], entry.valid)
                    if p.stages.footprint is not None:
                        k = p.textures.index(p.stages.resolve_textures[0])
                        p.stages.footprint(mfx, mfy, entry.values[0], d.infos[k], entry.footprint_rects())
                self._count("pixels_shaded", m)
        self._count("pixels_cached", n - m)
        if not entry.complete:
            entry.complete = _scissor_holds(fb, d.box)
        targets = tuple(t.array_for_drawing() for t in fb.colors[:n_out])
        if p.stages is None:
            with prof.section("merge"):
                shade_cache.copy_kept(fx, fy, tuple(entry.values), targets)
        else:
            with prof.section("fragment"), prof.section(p.section):
                p.stages.resolve(fx, fy, entry.values[0], d.uniforms, d.texels, d.infos, targets)
        return True

    def _texture_damage(self, fb: Framebuffer, d: _Draw, texture, changed: np.ndarray, out: np.ndarray) -> None:
        """Mark in `out` (fb's blocks) where prepared draw `d`, made again with an equal signature,
        may draw differently because the dynamic `texture` it reads changed in the texel blocks
        marked in `changed` (uint8, the texture's blocks; see softgfx.damage).

        Exact to the block when d is served by a complete shade-cache entry whose program tells the
        footprint of its resolve on that texture; otherwise all of d's box."""
        x0, y0, x1, y1 = d.box
        if x1 <= x0 or y1 <= y0 or not changed.any():
            return
        p = d.program
        entry = None
        if (self.incremental and p.stages is not None and p.stages.footprint is not None
                and p.stages.resolve_textures[:1] == (p.textures[d.textures.index(texture)],)
                and sum(t is texture for t in d.textures) == 1):
            n_out = min(p.outputs, len(fb.colors))
            key = self._cache_key(d, n_out)
            entry = fb.shade_cache.entries.get(key) if key is not None else None
        bx0, by0, bx1, by1 = x0 >> BLOCK_SHIFT, y0 >> BLOCK_SHIFT, (x1 - 1) >> BLOCK_SHIFT, (y1 - 1) >> BLOCK_SHIFT
        if entry is None or not entry.complete:
            out[by0:by1 + 1, bx0:bx1 + 1] = 1
            return
        summed = shade_cache.prefix_sum_2d(changed)
        shade_cache.footprint_hits(entry.footprint_rects(), bx0, by0, bx1, by1, summed, out)

    @staticmethod
    def _cache_key(d: _Draw, n_out: int):
        """Everything the prepared values of an opaque draw depend on, or None if it cannot be cached
        (a texture the kept part reads may change: a depth target seen as a texture)."""
        p = d.program
        resolve_only = p.stages.resolve_textures if p.stages is not None else ()
        textures = []
        for name, t in zip(p.textures, d.textures):
            if name in resolve_only:
                continue
            if t.dynamic:
                return None
            textures.append(t.serial)
        return (p.serial, d.mesh.serial, d.uniforms.tobytes(), tuple(textures), d.state.depth_test, n_out)

    # ------------------------------------------------------------------------- bookkeeping

    def _validate(self, fb, program, mesh, uniforms, textures, state) -> _Draw:
        if not isinstance(fb, Framebuffer):
            raise TypeError(f"draw: fb must be a Framebuffer, got {type(fb).__name__}")
        if not isinstance(program, Program):
            raise TypeError(f"draw: program must be a Program, got {type(program).__name__}")
        if not isinstance(mesh, Mesh):
            raise TypeError(f"draw: mesh must be a Mesh (see Mesh.from_meshdata), got {type(mesh).__name__}")
        if not isinstance(state, DrawState):
            raise TypeError(f"draw: state must be a DrawState, got {type(state).__name__}")
        if mesh.attributes.shape[1] < program.attributes:
            raise ValueError(f"draw: program {program.name} reads {program.attributes} attributes per vertex, "
                             f"mesh {mesh.name} has {mesh.attributes.shape[1]}")
        needs_depth = state.depth_test != "always" or state.depth_write
        if needs_depth and fb.depth is None:
            raise ValueError("draw: depth testing or writing needs a framebuffer with a depth target")
        if program.discards and state.depth_write:
            raise ValueError(f"draw: program {program.name} may discard fragments; draw it with depth_write=False")
        bound = tuple(textures.get(name) for name in program.textures)
        if len(textures) != len(bound) or not all(isinstance(t, Texture) for t in bound):
            self._check_textures(program, textures)
        self._count("draws", 1)
        return _Draw(program, mesh, program.pack_uniforms(uniforms), bound, state,
                     tuple([t.texels for t in bound]), tuple([t.info for t in bound]))

    @staticmethod
    def _check_textures(program, textures) -> None:
        """The error for textures that are not exactly the program's, each a Texture."""
        unknown = set(textures) - set(program.textures)
        if unknown:
            raise ValueError(f"draw: unknown texture(s) {sorted(unknown)} for program {program.name}; "
                             f"it samples {list(program.textures)}")
        for name in program.textures:
            if name not in textures:
                raise ValueError(f"draw: program {program.name} needs texture {name!r}")
            t = textures[name]
            if not isinstance(t, Texture):
                raise TypeError(f"draw: texture {name!r} must be a softgfx Texture, got {type(t).__name__}")

    def _count_setup(self, submitted: int, counts) -> None:
        st = self.stats
        c = counts.tolist()
        values = (("submitted", submitted), ("clipped", c[setup.ST_CLIPPED]),
                  ("culled", c[setup.ST_CULLED]), ("invalid", c[setup.ST_INVALID]),
                  ("outside", c[setup.ST_OUTSIDE]), ("empty", c[setup.ST_EMPTY]))
        st.submitted += values[0][1]
        st.clipped += values[1][1]
        st.culled += values[2][1]
        st.invalid += values[3][1]
        st.outside += values[4][1]
        st.empty += values[5][1]
        if self.profiler.enabled:
            for name, value in values:
                self.profiler.count(_COUNTER_NAMES.get(name, name), value)

    def _count(self, name: str, value: int) -> None:
        setattr(self.stats, name, getattr(self.stats, name) + value)
        if self.profiler.enabled:
            self.profiler.count(_COUNTER_NAMES.get(name, name), value)
