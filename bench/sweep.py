"""How the frame's cost grows with pixel count and with triangle count.

    pixels     the benchmark flight at a range of 16:9 resolutions (320x180 .. 1280x720 by default)
    triangles  at one resolution, two ways of adding triangles:
               - subdivision: the asteroids' base icosphere subdivided s times (20 x 4^s triangles
                 each; the game uses s = 3), set as the renderer's `assets.asteroid_base` before
                 the first frame (each asteroid's displaced mesh is built from it);
               - asteroid count: the flight's world plus extra asteroids (CrowdedWorld), fixed in
                 place in the visible field, spinning, fully faded in; the GameRenderer keeps a
                 mesh cache of 4 slots (one per asteroid of the game's pool), which is widened to
                 the number of asteroids drawn (`widen_asteroid_slots`).

Each point is a short run of the flight (`frames` after `warmup`); a straight line fitted by
least squares gives the cost per million pixels and per thousand triangles submitted.
"""
from __future__ import annotations

import numpy as np

from .profiler import PASSES
from .stats import fit_line

DEFAULT_PIXEL_SIZES = ((320, 180), (480, 270), (640, 360), (806, 453), (960, 540), (1152, 648), (1280, 720))
DEFAULT_SUBDIVISIONS = (1, 2, 3, 4, 5)
DEFAULT_ASTEROID_COUNTS = (4, 8, 16, 32)
GAME_SUBDIVISIONS = 3
EXTRA_ASTEROID_Z = (-100.0, -15.0)


class CrowdedWorld:
    """A World with `total` asteroids: the world's own (its pool of 4) then extra ones.

    Every World attribute reads through to the wrapped world, except the asteroid arrays
    (ast_*), which are the world's followed by the extras'; call `update()` after each tick.
    The extras come from their own game.sim.pools.AsteroidPool, spawned once with a seeded
    generator at depths spread over EXTRA_ASTEROID_Z, and spin with the world's clock."""

    _FIELDS = ("active", "pos", "rot", "scale", "p", "noise_k", "alpha", "desat", "seed_serial", "radius",
               "spin", "scale_k")

    def __init__(self, world, total: int, seed: int = 0):
        from game.sim.pools import AsteroidPool
        own = world.ast_active.shape[0]
        extra = max(0, int(total) - own)
        self._world = world
        self._extra = extra
        self._pool = AsteroidPool(max(extra, 1))   # a pool cannot be empty; only [:extra] is used
        rng = np.random.default_rng(seed)
        zs = np.linspace(EXTRA_ASTEROID_Z[0], EXTRA_ASTEROID_Z[1], extra) if extra else []
        for i, z in enumerate(zs):
            self._pool.spawn(i, float(z), rng)
        self._pool.alpha[:] = 1.0
        self.update()

    def update(self) -> None:
        w, pool, n = self._world, self._pool, self._extra
        pool.rot[:] = pool.spin * float(w.time)
        for f in self._FIELDS:
            setattr(self, "ast_" + f, np.concatenate([getattr(w, "ast_" + f), getattr(pool, f)[:n]]))

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.__dict__["_world"], name)


def widen_asteroid_slots(renderer, count: int) -> None:
    """Let the renderer draw `count` asteroids (its per-slot mesh cache has one entry per slot)."""
    meshes = getattr(renderer, "_asteroids", None)
    serials = getattr(renderer, "_asteroid_serials", None)
    if not isinstance(meshes, list) or not isinstance(serials, list):
        raise RuntimeError("the asteroid-count sweep needs GameRenderer's per-slot asteroid cache "
                           "(_asteroids, _asteroid_serials lists); game.render.frame has changed")
    if len(meshes) < count:
        meshes.extend([None] * (count - len(meshes)))
        serials.extend([-1] * (count - len(serials)))


def set_asteroid_subdivisions(renderer, subdivisions: int) -> None:
    """Replace the asteroids' base mesh by an icosphere subdivided `subdivisions` times."""
    from game.assets.primitives import icosphere
    from softgfx.pipeline import Mesh
    renderer.assets.asteroid_base = Mesh.from_meshdata(icosphere(int(subdivisions)),
                                                       f"asteroid base (subdivisions {subdivisions})")


def _crowded_worlds(warmup: int, frames: int, seed, total: int):
    from .flight import benchmark_worlds
    crowd = None
    for index, world in benchmark_worlds(warmup, frames, seed):
        if crowd is None:
            crowd = CrowdedWorld(world, total, seed=12345)
        else:
            crowd.update()
        yield index, crowd


def _point(run: dict, **extra) -> dict:
    s, w = run["summary"], run["work"]
    return {**extra, "width": run["width"], "height": run["height"], "pixels": run["width"] * run["height"],
            "triangles_submitted": w["triangles_submitted"], "triangles_rasterized": w["triangles_rasterized"],
            "pixels_shaded": w["pixels_shaded"], "frame_ms": s["frame"]["median"], "frame_p95_ms": s["frame"]["p95"],
            "passes_ms": {p: s["passes"][p]["median"] for p in PASSES},
            "outside_passes_ms": s["outside_passes"]["median"],
            "python_ms": s["python"]["median"], "kernel_ms": s["kernel"]["median"], "cpu_load": run["cpu_load"]}


def _fits(points: list[dict], xkey: str, scale: float) -> dict:
    xs = [p[xkey] / scale for p in points]
    out = {"frame": fit_line(xs, [p["frame_ms"] for p in points])}
    for name in PASSES:
        out[name] = fit_line(xs, [p["passes_ms"][name] for p in points])
    out["python"] = fit_line(xs, [p["python_ms"] for p in points]) if all(
        p["python_ms"] is not None for p in points) else None
    return out


def run_sweep(pixel_sizes=DEFAULT_PIXEL_SIZES, subdivisions=DEFAULT_SUBDIVISIONS,
              asteroid_counts=DEFAULT_ASTEROID_COUNTS, triangle_size=(806, 453), frames: int = 20,
              warmup: int = 3, seed: int | None = None, preset: str = "full", progress=None) -> dict:
    """Run the sweep in this process; returns {'pixels': [...], 'subdivision': [...], 'asteroids':
    [...], 'fits': {...}} with one point per run (medians) and the fitted lines."""
    from .measure import run_config

    def note(msg):
        if progress is not None:
            progress(msg)

    def run(width, height, **kw):
        return run_config(preset, int(width), int(height), frames, warmup, seed, keep_trace=False,
                          keep_frames=False, **kw)

    pixels = []
    for w, h in pixel_sizes:
        note(f"sweep: {w}x{h}")
        pixels.append(_point(run(w, h), varied="pixels"))
    tw, th = triangle_size
    subdiv = []
    for s in subdivisions:
        note(f"sweep: asteroid icosphere subdivided {s} times at {tw}x{th}")
        r = run(tw, th, renderer_hook=lambda rr, s=s: set_asteroid_subdivisions(rr, s))
        subdiv.append(_point(r, varied="subdivision", subdivisions=int(s), asteroids=4,
                             triangles_per_asteroid=20 * 4 ** int(s)))
    crowd = []
    for n in asteroid_counts:
        note(f"sweep: {n} asteroids at {tw}x{th}")
        r = run(tw, th, renderer_hook=lambda rr, n=n: widen_asteroid_slots(rr, n),
                worlds=_crowded_worlds(warmup, frames, seed, int(n)))
        crowd.append(_point(r, varied="asteroids", subdivisions=GAME_SUBDIVISIONS, asteroids=int(n),
                            triangles_per_asteroid=20 * 4 ** GAME_SUBDIVISIONS))
    fits = {"ms_per_mpixel": _fits(pixels, "pixels", 1e6) if len(pixels) > 1 else None,
            "ms_per_ktriangle_subdivision": _fits(subdiv, "triangles_submitted", 1e3) if len(subdiv) > 1 else None,
            "ms_per_ktriangle_asteroids": _fits(crowd, "triangles_submitted", 1e3) if len(crowd) > 1 else None}
    return {"preset": preset, "frames": frames, "warmup": warmup, "triangle_size": [tw, th],
            "pixels": pixels, "subdivision": subdiv, "asteroids": crowd, "fits": fits}
