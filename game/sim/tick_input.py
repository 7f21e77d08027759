"""TickInput: the player's controls held during one simulation tick, and its one-byte encoding.

A TickInput says which keys are *held* this tick; the world derives key-down edges itself (SPACE
fires once per press, R restarts once per press). The byte encoding is what replays store.

TickInput is immutable, and all 64 possible values are built once at import: `from_bits` hands out
those shared instances, so a steady stream of inputs (replays, the autopilot) allocates nothing.
"""

from dataclasses import dataclass

BIT_UP = 1
BIT_DOWN = 2
BIT_LEFT = 4
BIT_RIGHT = 8
BIT_FIRE = 16
BIT_RESTART = 32
ALL_BITS = BIT_UP | BIT_DOWN | BIT_LEFT | BIT_RIGHT | BIT_FIRE | BIT_RESTART


@dataclass(frozen=True, slots=True)
class TickInput:
    """Controls held during one tick: W/S (up/down), A/D (left/right), SPACE (fire), R (restart)."""

    up: bool = False
    down: bool = False
    left: bool = False
    right: bool = False
    fire: bool = False
    restart: bool = False

    def to_bits(self) -> int:
        """This input as one byte (0..63): up=1, down=2, left=4, right=8, fire=16, restart=32."""
        return ((BIT_UP if self.up else 0) | (BIT_DOWN if self.down else 0)
                | (BIT_LEFT if self.left else 0) | (BIT_RIGHT if self.right else 0)
                | (BIT_FIRE if self.fire else 0) | (BIT_RESTART if self.restart else 0))

    @staticmethod
    def from_bits(bits: int) -> "TickInput":
        """The (shared, immutable) TickInput encoded by `bits`; ValueError for unknown bits."""
        try:
            if 0 <= bits <= ALL_BITS:
                return _BY_BITS[bits]          # accepts int and numpy integers alike
        except TypeError:
            pass
        raise ValueError(f"TickInput bits must be an integer in 0..{ALL_BITS}, got {bits!r}")


_BY_BITS = tuple(
    TickInput(up=bool(b & BIT_UP), down=bool(b & BIT_DOWN), left=bool(b & BIT_LEFT),
              right=bool(b & BIT_RIGHT), fire=bool(b & BIT_FIRE), restart=bool(b & BIT_RESTART))
    for b in range(ALL_BITS + 1))

NO_INPUT = _BY_BITS[0]
"""No key held."""
