"""One game being played, stepped one way by every driver of the game.

A Session owns the World, what chooses each tick's input (the window's InputLatch, a replay, the
autopilot), the replay being recorded, the best score (saved when a round beats it), the renderer
and the game-over screen. Its step runs ticks (each: the input chosen, recorded, World.step, the
score kept) and renders the world after them. The drivers:

- the window (game.window_loop.GameApp) runs `advance` on its thread and renders the session's
  world on a render thread, and shows `game_over_block` as a text overlay;
- headless flights (game.headless.fly) `step` TICKS_PER_FRAME ticks a frame and draw the same
  game-over screen into the picture (`draw_game_over`);
- the autopilot flights of the figures and the bench (game.flight.fly), the warm-up renders
  (game.warm_up) and the kernel-list recorder (game.kernel_signatures) step it too.
"""

from __future__ import annotations

import numpy as np

from game import overlay
from game.best_score import save_best_score
from game.sim import EVENT_LASER_FIRED, EVENT_ROUND_STARTED, TickInput


def replay_input(inputs: bytes):
    """A session's `next_input` that plays recorded input bytes back, one a tick, then None."""
    ticks = iter(inputs)
    from_bits = TickInput.from_bits

    def next_input(world):
        bits = next(ticks, None)
        return None if bits is None else from_bits(bits)

    return next_input


class Session:
    """One game: the world, its input, its recording, its best score, its renderer.

    next_input(world) -> TickInput, or None when the input has run out (a replay's end: the
    session then runs no more ticks and `inputs_ended` is True). renderer: has render(world) ->
    uint8 (h, w, 3), or None for a session that is only stepped. recorder: a game.replay.
    ReplayWriter that gets every tick's input. best_score_path: where to save the best score when
    a round raises it (None: the default place; False: never save). can_restart: whether the
    game-over screen offers R (not when a replay or the autopilot plays).
    """

    def __init__(self, world, renderer, next_input, *, recorder=None, best_score_path=False,
                 can_restart: bool = False):
        self.world = world
        self.renderer = renderer
        self.next_input = next_input
        self.recorder = recorder
        self.best_score_path = best_score_path
        self.can_restart = can_restart
        self.inputs_ended = False
        self.lasers_fired = 0
        self._saved_best = world.best_score
        self._round_best_before = world.best_score   # the best score when this round began

    def advance(self, ticks: int) -> int:
        """Run up to `ticks` simulation ticks; returns how many ran (fewer once the input ends)."""
        world = self.world
        ran = 0
        for _ in range(ticks):
            tick_input = self.next_input(world)
            if tick_input is None:
                self.inputs_ended = True
                break
            if self.recorder is not None:
                self.recorder.record(tick_input)
            world.step(tick_input)
            ran += 1
            events = world.events
            if events & EVENT_LASER_FIRED:
                self.lasers_fired += 1
            if world.best_score > self._saved_best:
                self._save_best(world.best_score)     # a round just ended with a new best
            if events & EVENT_ROUND_STARTED:
                self._round_best_before = world.best_score
        return ran

    def _save_best(self, score: int) -> None:
        self._saved_best = score
        if self.best_score_path is not False:
            save_best_score(score, self.best_score_path)

    def render(self) -> np.ndarray:
        """The picture of the world as it is (the renderer's own array: read or copy it)."""
        return self.renderer.render(self.world)

    def step(self, ticks: int) -> np.ndarray:
        """Run up to `ticks` ticks, then render the world after them."""
        self.advance(ticks)
        return self.render()

    def game_over_block(self):
        """The game-over screen (an overlay.TextBlock) while the round is over, else None."""
        world = self.world
        if not world.game_over:
            return None
        return overlay.game_over_block(
            world.score, world.best_score,
            new_best=world.score > 0 and world.score > self._round_best_before,
            can_restart=self.can_restart)

    def draw_game_over(self, picture: np.ndarray) -> np.ndarray:
        """`picture` with the game-over screen drawn in while the round is over (a new array),
        else `picture` itself: what a headless frame shows where the window overlays text."""
        block = self.game_over_block()
        if block is None:
            return picture
        from PIL import Image
        image = Image.fromarray(np.ascontiguousarray(picture), "RGB")
        overlay.draw_blocks(image, (block,))
        return np.asarray(image)
