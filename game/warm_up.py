"""The warm-up renders: frames of a scratch world rendered before the window's clock starts.

The window renders WARM_UP_RENDERS frames behind its loading screen, so that every kernel is
loaded from numba's cache before play; the kernel-list recorder (game.kernel_signatures) renders
the same frames, so that their kernels are on the first run's list.
"""

from __future__ import annotations

from game.session import Session
from game.sim import TickInput, World

WARM_UP_RENDERS = 3
"""Frames rendered behind the loading screen before the clock starts, of a scratch world that
starts like the game's and flies a few ticks with the laser firing. The first loads most kernels
from numba's cache; the rest (damage comparison, shade-cache lookups, FXAA re-planning) are first
needed by a frame that differs from the one before, and cost the game's second frame 40-60 ms
(two or three missed ticks) without this. Renders are exact whatever the caches hold, so what is
shown afterwards is the same bits."""
WARM_UP_TICKS = 2
"""Ticks the scratch world flies between two warm-up frames."""


def warm_up_worlds(seed: int, endless: bool = False, renders: int = WARM_UP_RENDERS):
    """The scratch world the warm-up renders, at each of its `renders` frames: the game's start,
    flown WARM_UP_TICKS ticks with the laser firing between two frames (one World, stepped)."""
    firing = TickInput(fire=True)
    scratch = Session(World(seed, endless=endless), None, lambda world: firing)
    for i in range(renders):
        scratch.advance(WARM_UP_TICKS if i else 0)
        yield scratch.world
