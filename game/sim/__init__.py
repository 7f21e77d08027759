"""The SpaceFlight game simulation, independent of rendering.

`World` holds the whole game state as preallocated arrays and scalars and advances it one fixed
1/60 s tick per `World.step(TickInput)`; `Autopilot` plays it (demos, soak tests, benchmarks).
"""

from .constants import DT, TICK_RATE
from .tick_input import NO_INPUT, TickInput
from .world import (
    EVENT_ASTEROID_SHOT, EVENT_GAME_OVER, EVENT_LASER_FIRED, EVENT_ROUND_STARTED, EVENT_SHIP_HIT,
    SIM_RULES_VERSION, World,
)
from .autopilot import Autopilot

__all__ = [
    "DT", "TICK_RATE", "NO_INPUT", "TickInput", "World", "Autopilot", "SIM_RULES_VERSION",
    "EVENT_ASTEROID_SHOT", "EVENT_GAME_OVER", "EVENT_LASER_FIRED", "EVENT_ROUND_STARTED",
    "EVENT_SHIP_HIT",
]
