"""The benchmark flight and the quality presets (game.settings): what is rendered, identically on
every run.

The flight is `game.flight.fly(FLIGHT_SEED)`, the autopilot's deterministic flight. The measured
frames start at the flight's first busy moment (`game.flight.first_busy_tick`: a laser in flight,
an explosion, several asteroids, the hologram on and a score), so the measured window shows every
effect from its first frame; the warm-up frames are the ones just before it. One frame is
TICKS_PER_FRAME simulation ticks (1/30 s of game time, as in the headless recordings), so 120
frames are 4 s of play: asteroids fly past, lasers fire, asteroids explode.
"""
from __future__ import annotations

from game.settings import PRESETS, TICKS_PER_FRAME


def preset_options(name: str) -> dict:
    """GameRenderer keyword options of a preset; ValueError for an unknown name."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; choose from {', '.join(PRESETS)}")
    return dict(PRESETS[name])


def flight_window(warmup: int, frames: int, seed: int | None = None) -> dict:
    """The ticks rendered: {'seed', 'first_tick' (first warm-up frame), 'measured_tick' (first
    measured frame), 'ticks_per_frame', 'warmup', 'frames'}."""
    from game.flight import FLIGHT_SEED, first_busy_tick
    seed = FLIGHT_SEED if seed is None else int(seed)
    busy = first_busy_tick(seed)
    first = max(TICKS_PER_FRAME, busy - warmup * TICKS_PER_FRAME)
    return {"seed": seed, "first_tick": first, "measured_tick": first + warmup * TICKS_PER_FRAME,
            "ticks_per_frame": TICKS_PER_FRAME, "warmup": int(warmup), "frames": int(frames)}


def benchmark_worlds(warmup: int, frames: int, seed: int | None = None):
    """Yield (index, world) for the warmup + frames frames of the flight (index < warmup: warm-up).

    The world is the same object each time, updated in place (as game.flight.fly yields it)."""
    from game.flight import fly
    win = flight_window(warmup, frames, seed)
    last = win["first_tick"] + (warmup + frames - 1) * TICKS_PER_FRAME
    index = 0
    for world in fly(win["seed"], last):
        if world.tick < win["first_tick"] or (world.tick - win["first_tick"]) % TICKS_PER_FRAME:
            continue
        yield index, world
        index += 1
