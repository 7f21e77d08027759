"""The player's input, from a key's name to the TickInput of a tick, in one place.

    key name (both displays) --KEY_NAME_ACTIONS--> action --ACTION_BITS--> TickInput bit

The displays (game.display) turn key events into actions with KEY_NAME_ACTIONS; the window loop
hands game actions to an InputLatch and application commands act at once; the latch makes one
TickInput per tick from the actions, with ACTION_BITS.
"""

from __future__ import annotations

from game.sim.tick_input import (
    BIT_DOWN, BIT_FIRE, BIT_LEFT, BIT_RESTART, BIT_RIGHT, BIT_UP, TickInput,
)

# Game actions: what they hold goes to the simulation, through an InputLatch.
ACTION_UP = "up"
ACTION_DOWN = "down"
ACTION_LEFT = "left"
ACTION_RIGHT = "right"
ACTION_FIRE = "fire"
ACTION_RESTART = "restart"
GAME_ACTIONS = (ACTION_UP, ACTION_DOWN, ACTION_LEFT, ACTION_RIGHT, ACTION_FIRE, ACTION_RESTART)

# Application commands: act once per key press.
ACTION_PAUSE = "pause"
ACTION_QUIT = "quit"
ACTION_STATS = "stats"
ACTION_FULLSCREEN = "fullscreen"
COMMAND_ACTIONS = (ACTION_PAUSE, ACTION_QUIT, ACTION_STATS, ACTION_FULLSCREEN)

# Key names (lower case, as both toolkits spell them after normalisation) -> action.
KEY_NAME_ACTIONS = {
    "w": ACTION_UP, "up": ACTION_UP,
    "s": ACTION_DOWN, "down": ACTION_DOWN,
    "a": ACTION_LEFT, "left": ACTION_LEFT,
    "d": ACTION_RIGHT, "right": ACTION_RIGHT,
    "space": ACTION_FIRE,
    "r": ACTION_RESTART,
    "p": ACTION_PAUSE,
    "escape": ACTION_QUIT,
    "f3": ACTION_STATS,
    "f11": ACTION_FULLSCREEN,
}

# Game action -> its TickInput bit. Movement holds; fire and restart act on key-down edges inside
# World.step (see InputLatch).
ACTION_BITS = {
    ACTION_UP: BIT_UP, ACTION_DOWN: BIT_DOWN, ACTION_LEFT: BIT_LEFT, ACTION_RIGHT: BIT_RIGHT,
    ACTION_FIRE: BIT_FIRE, ACTION_RESTART: BIT_RESTART,
}
EDGE_ACTIONS = (ACTION_FIRE, ACTION_RESTART)
MOVE_ACTIONS = tuple(a for a in GAME_ACTIONS if a not in EDGE_ACTIONS)


class InputLatch:
    """Key events between ticks -> one TickInput per tick, so that no key press is ever lost.

    press()/release() may come at any time (several per tick, or none for many ticks);
    next_tick_input() is called once per simulation tick.

    - Movement keys: held during a tick if held when it starts, or pressed at any moment since
      the previous tick (a tap shorter than a tick still moves the ship for one tick).
    - SPACE and R act on key-down edges inside World.step, which sees only what each tick holds.
      So each press is latched (up to MAX_PENDING) and delivered as its own edge: "held" for one
      tick, with a "released" tick put in between when the previous tick already held the key.
      A press and release between two ticks thus fires once, and two quick taps fire twice.
    """

    MAX_PENDING = 4

    def __init__(self):
        self._held: set[str] = set()
        self._tapped: set[str] = set()
        self._pending = {action: 0 for action in EDGE_ACTIONS}
        self._last_sent = {action: False for action in EDGE_ACTIONS}

    def press(self, action: str) -> None:
        if action not in GAME_ACTIONS:
            raise ValueError(f"not a game action: {action!r}")
        if action in self._held:
            return                               # auto-repeat: not a new press
        self._held.add(action)
        self._tapped.add(action)
        if action in self._pending:
            self._pending[action] = min(self._pending[action] + 1, self.MAX_PENDING)

    def release(self, action: str) -> None:
        self._held.discard(action)

    def release_all(self) -> None:
        self._held.clear()

    def drop_pending(self) -> None:
        """Forget taps not yet delivered (after a pause: presses made while paused do nothing)."""
        self._tapped.clear()
        for action in self._pending:
            self._pending[action] = 0

    @property
    def held(self) -> frozenset:
        return frozenset(self._held)

    def next_tick_input(self) -> TickInput:
        bits = 0
        for action in MOVE_ACTIONS:
            if action in self._held or action in self._tapped:
                bits |= ACTION_BITS[action]
        for action in EDGE_ACTIONS:
            if self._pending[action] > 0:
                if self._last_sent[action]:
                    sent = False                 # a released tick first, so the press is an edge
                else:
                    sent = True
                    self._pending[action] -= 1
            else:
                sent = action in self._held
            self._last_sent[action] = sent
            if sent:
                bits |= ACTION_BITS[action]
        self._tapped.clear()
        return TickInput.from_bits(bits)
