"""game.session: the one step that the window and the headless flights share.

The same inputs through the window's loop (GameApp with a fake display and clock) and through a
headless flight (game.headless.fly) give the same world and the same picture at every frame,
game-over screen included, with the real renderer.
"""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from game import overlay
from game.headless import TICKS_PER_FRAME, fly
from game.replay import Replay, world_state_digest
from game.session import Session, replay_input
from game.sim import NO_INPUT, TickInput, World
from game.sim.constants import SHIP_HIT_OFFSET_Y, SHIP_HIT_OFFSET_Z
from game.sim.tick_input import BIT_FIRE, BIT_LEFT, BIT_RESTART, BIT_RIGHT, BIT_UP
from game.window_loop import GameApp

from test_app import DotRenderer, FakeClock


def put_asteroid_on_the_ship(world) -> None:
    """A faded-in asteroid in the ship's hit sphere (slot 0): the next tick is a hit."""
    world.ast_active[0] = True
    world.ast_alpha[0] = 1.0
    world.ast_pos[0] = (world.ship_pos[0], world.ship_pos[1] + SHIP_HIT_OFFSET_Y,
                        world.ship_pos[2] + SHIP_HIT_OFFSET_Z)


def doomed_world() -> World:
    """A world hit twice, with a third hit coming at its next tick: that tick ends the round
    with a new best score (5 over 2)."""
    world = World(9, best_score=2)
    world.score = 5
    for _ in range(2):
        put_asteroid_on_the_ship(world)
        world.step(NO_INPUT)
    put_asteroid_on_the_ship(world)
    assert not world.game_over
    return world


def flight_inputs() -> bytes:
    """The fatal hit, game over for 9 ticks, R (a new round), then 48 ticks of flying right,
    left and up, firing."""
    ticks = [0] * 10 + [BIT_RESTART, 0]
    for i in range(48):
        ticks.append((BIT_RIGHT if i < 30 else BIT_LEFT) | (BIT_UP if i % 3 else 0)
                     | (BIT_FIRE if i % 2 else 0))
    return bytes(ticks)


class RecordingDisplay:
    """A fake display that keeps a copy of the last frame shown with its text drawn in, whether
    that text was the game-over screen, and the state of the world it showed (frames are the
    renderer's own arrays, reused in place: they are copied)."""

    name = "fake"

    def __init__(self):
        self.app = None
        self.closed = False
        self.fullscreen = False
        self.window_size = (128, 72)
        self.last = None

    def poll(self, sink):
        pass

    def present(self, frame, blocks=()):
        image = Image.fromarray(np.ascontiguousarray(frame), "RGB")
        overlay.draw_blocks(image, tuple(blocks))
        world = self.app.world
        game_over = any(b.lines[0] == "GAME OVER" for b in blocks)
        self.last = (int(world.tick), world_state_digest(world), np.asarray(image).copy(),
                     game_over)

    def set_fullscreen(self, on):
        self.fullscreen = on


def window_frames(renderer, inputs: bytes, frames: int):
    """The window's new frames of a replay of `inputs`: the loop run with a clock that moves
    TICKS_PER_FRAME ticks (and a bit) a frame, so that each frame is TICKS_PER_FRAME ticks on."""
    clock = FakeClock()
    display = RecordingDisplay()
    app = GameApp(doomed_world(), display, renderer,
                  replay=Replay(seed=9, endless=False, inputs=inputs), best_score_path=False,
                  clock=clock, sleep=lambda seconds: None, max_catch_up=TICKS_PER_FRAME)
    display.app = app
    shown = []
    for _ in range(frames + 1):           # the first frame shows the start, before any tick
        before = app.frames_presented
        app.run_frame()
        if app.frames_presented > before:
            shown.append(display.last)
        clock.advance((TICKS_PER_FRAME + 0.5) / 60.0)
    return shown


def headless_frames(renderer, inputs: bytes, frames: int):
    world = doomed_world()
    return [(int(world.tick), world_state_digest(world), np.array(frame))
            for frame in fly(world, frames, renderer, inputs=inputs)]


@pytest.mark.parametrize("real", [False, True], ids=["dot renderer", "game renderer"])
def test_the_window_and_a_headless_flight_step_to_the_same_frames(real):
    inputs = flight_inputs()
    frames = len(inputs) // TICKS_PER_FRAME
    if real:
        from game.render import GameRenderer      # (an import error fails the test: never a skip)
        make = lambda: GameRenderer(64, 36)       # noqa: E731
    else:
        make = lambda: DotRenderer(64, 36)        # noqa: E731
    start_tick = doomed_world().tick
    window = window_frames(make(), inputs, frames)
    headless = headless_frames(make(), inputs, frames)
    assert window[0][0] == start_tick            # the window's first frame: before any tick
    window = window[1:]
    assert [w[0] for w in window] == [start_tick + TICKS_PER_FRAME * k
                                      for k in range(1, frames + 1)]
    assert [h[0] for h in headless] == [w[0] for w in window]
    for (tick, w_digest, w_image, _), (_, h_digest, h_image) in zip(window, headless):
        assert w_digest == h_digest, f"the worlds differ at tick {tick}"
        assert w_image.tobytes() == h_image.tobytes(), f"the pictures differ at tick {tick}"
    # the game-over screen, with its new best, is up until the R (the 11th input); then a round
    assert [w[3] for w in window] == [True] * 5 + [False] * (frames - 5)


def test_the_game_over_screen_says_new_best_and_goes_with_the_round():
    world = doomed_world()
    session = Session(world, DotRenderer(160, 90), replay_input(bytes([0, BIT_RESTART, 0])))
    assert session.game_over_block() is None
    assert session.advance(1) == 1 and world.game_over       # the third hit
    block = session.game_over_block()
    assert block.lines[0] == "GAME OVER" and any("new best" in line for line in block.lines)
    assert not any(line.startswith("R to play again") for line in block.lines)   # a replay
    plain = session.render().copy()
    drawn = session.draw_game_over(plain)
    assert (drawn != plain).any()                # the screen's text is drawn in
    session.advance(1)                           # R: a new round
    assert not world.game_over and session.game_over_block() is None
    picture = session.render()
    assert session.draw_game_over(picture) is picture
    assert session.advance(5) == 1 and session.inputs_ended   # one tick was left


def test_a_session_records_every_tick_and_saves_a_new_best(tmp_path):
    from game.best_score import load_best_score
    from game.replay import ReplayWriter, load_replay

    path, best = tmp_path / "r.sfr", tmp_path / "best.json"
    world = World(9, best_score=2)
    world.score = 5
    # fire on every other tick of the first 20, then fly on until the lasers are gone
    pilot = lambda w: TickInput(fire=w.tick < 20 and w.tick % 2 == 0)      # noqa: E731
    with ReplayWriter(path, 9) as recorder:
        session = Session(world, None, pilot, recorder=recorder, best_score_path=best)
        assert session.advance(80) == 80
        assert session.lasers_fired > 0 and not best.exists()
        for _ in range(3):                        # three hits end the round: a new best, saved
            put_asteroid_on_the_ship(world)
            session.advance(1)
    assert world.game_over and load_best_score(best) == world.score >= 5
    replay = load_replay(path)
    assert replay.tick_count == world.tick == 83
    assert not session.inputs_ended               # a pilot's input never runs out
