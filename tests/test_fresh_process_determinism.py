"""Determinism where it can break: fresh processes with another PYTHONHASHSEED and thread count.

A check inside one process can only catch a global random generator left running; a set iterated
in hash order, a dict keyed by id(), a reduction whose order depends on the thread count or a
cache read back differently show only in another process. The same script runs in two fresh
interpreters (hash seed 0 and one thread; hash seed 4242 and two threads), with an empty asset
cache each, and prints a digest for each of the noise functions, the simulation with the
autopilot, the procedural textures and meshes, the demo scene and a game frame.
"""
from __future__ import annotations

import tempfile

from conftest import run_python

SCRIPT = r'''
import hashlib
import numpy as np


def h(*arrays):
    d = hashlib.sha256()
    for a in arrays:
        d.update(np.ascontiguousarray(a).tobytes())
    return d.hexdigest()[:16]


def mesh_digest(m):
    return h(m.positions, m.normals, m.uvs, m.tangents, m.indices)


from softgfx import noise
r = np.random.default_rng(3)
P = r.uniform(-100.0, 100.0, (4000, 3))
print("pnoise_array", h(noise.pnoise_array(P, np.full(3, 90.0))))
print("value_noise1", h(np.array([noise.value_noise1(v) for v in r.uniform(-1e4, 1e4, 500)], np.float32)))

from game.replay import world_state_digest
from game.sim import Autopilot, World
w, pilot = World(5), Autopilot(6, lapse_rate=0.3)
for _ in range(900):
    w.step(pilot.decide(w))
print("autopilot", world_state_digest(w))

from game.assets import textures as tx
for name, make in (("moon", lambda: tx.make_moon_ground(7, size=64)), ("rock", lambda: tx.make_asteroid_rock(7, size=64)),
                   ("sky", lambda: {"sky": tx.make_sky(7, size=(128, 64))}),
                   ("explosion", lambda: {"sheet": tx.make_explosion_sheet(7, frame_size=16)})):
    out = make()
    print("texture", name, h(*[out[k] for k in sorted(out)]))

from game.assets.ship import make_ship
from game.assets.bust import make_bust
ship, ship_tex = make_ship(0)
print("ship", mesh_digest(ship), h(*[ship_tex[k] for k in sorted(ship_tex)]))
print("bust", mesh_digest(make_bust(0)))

from softgfx.demo import render_demo
print("demo", h(render_demo(96, 64, seed=3, tile_size=24)))

from bench.flight import benchmark_worlds
from game.render.frame import GameRenderer
renderer = GameRenderer(128, 72, seed=7)
print("frames", h(*[renderer.render(world).copy() for _, world in benchmark_worlds(0, 4)]))
'''


def test_fresh_processes_with_other_hash_seeds_and_threads_agree():
    outs = []
    for seed, threads in (("0", "1"), ("4242", "2")):
        with tempfile.TemporaryDirectory() as assets:
            outs.append(run_python(SCRIPT, env={"PYTHONHASHSEED": seed, "NUMBA_NUM_THREADS": threads,
                                                "SPACEFLIGHT_CACHE_DIR": assets}))
    lines = outs[0].strip().splitlines()
    assert len(lines) == 11, outs[0]
    assert outs[0] == outs[1], "\n".join(f"{a}  |  {b}" for a, b in zip(lines, outs[1].strip().splitlines()) if a != b)
