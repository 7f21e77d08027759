"""The benchmark flight and the quality presets: what is rendered, identically on every run.

The flight is `game.flight.fly(FLIGHT_SEED)`, the autopilot's deterministic flight. The measured
frames start at the flight's first busy moment (`game.flight.first_busy_tick`: a laser in flight,
an explosion, several asteroids, the hologram on and a score), so the measured window shows every
effect from its first frame; the warm-up frames are the ones just before it. One frame is
TICKS_PER_FRAME simulation ticks (1/30 s of game time, as in the headless recordings), so 120
frames are 4 s of play: asteroids fly past, lasers fire, asteroids explode.
"""
from __future__ import annotations

TICKS_PER_FRAME = 2

# The write-up's quality is the GameRenderer's defaults: a 1024x1024 shadow map with 3x3 PCF,
# full-resolution MRT (colour + bright), 3 x (horizontal + vertical) bloom blur at full
# resolution, Lottes' full FXAA ("quality"). 'fast' trades quality for time; 'nocache' renders the
# full preset's picture without reusing anything from the frame before.
PRESETS: dict[str, dict] = {
    "full": {},
    # Console FXAA measured slower than the quality path here: not used. With damage tracking the
    # half-size bloom measured slower than the full-size one (its downsampling reads the whole
    # bright target every frame, the full-size blur only the glowing spans).
    "fast": {"bloom_levels": 1},
    # The same picture, bit for bit, with nothing kept between frames: what the full preset would
    # cost without damage tracking, the shade cache, FXAA's history and the pre-rendered sky (every
    # block redrawn and every visible pixel shaded every frame).
    "nocache": {"cache_static": False},
}

PRESET_DESCRIPTIONS = {
    "full": "write-up quality: 1024x1024 shadow map + 3x3 PCF, full-res MRT, 3 x (H+V) blur, FXAA quality",
    "fast": "bloom at 1/2 resolution; otherwise as full",
    "nocache": "as full, the same bits, but nothing kept between frames (every block redrawn, no shade "
               "cache, no FXAA history, sky drawn each frame)",
}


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
