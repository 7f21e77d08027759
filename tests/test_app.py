"""The main loop's pieces with a fake clock: fixed-step catch-up, input latching, the app.

Pure unit tests: no window, no real renderer (except one check that rendering leaves the world
untouched).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from game.cli import parse_size
from game.input import InputLatch
from game.pacing import MAX_CATCH_UP_STEPS, FixedStepScheduler, RateMeter
from game.settings import DEFAULT_INTERNAL_SIZE
from game.window_loop import GameApp
from game.best_score import load_best_score
from game.overlay import TextBlock
from game.replay import ReplayWriter, load_replay, simulate_replay, world_state_digest
from game.sim import DT, TickInput, World
from game.sim.constants import SHIP_HIT_OFFSET_Y, SHIP_HIT_OFFSET_Z
from game.sim.tick_input import BIT_DOWN, BIT_FIRE, BIT_LEFT, BIT_RESTART, BIT_RIGHT, BIT_UP


class FakeClock:
    """A clock that moves only when told (seconds)."""

    def __init__(self, t: float = 100.0):
        self.t = t

    def __call__(self) -> float:
        return self.t

    def advance(self, dt: float) -> None:
        self.t += dt


class DotRenderer:
    """Test double: the ship and asteroids as coloured squares (reads the world only); each
    render takes `cost` seconds of the fake clock."""

    def __init__(self, width=64, height=36, clock=None, cost=0.0):
        self.width, self.height = width, height
        self.clock, self.cost = clock, cost
        self.profiler = None
        self.calls = 0

    def render(self, world) -> np.ndarray:
        self.calls += 1
        if self.clock is not None:
            self.clock.advance(self.cost)
        img = np.zeros((self.height, self.width, 3), np.uint8)
        x = int((world.ship_pos[0] + 10) / 20 * (self.width - 1))
        y = int((6 - world.ship_pos[1]) / 12 * (self.height - 1))
        img[max(0, y - 1):y + 2, max(0, x - 1):x + 2] = 255
        return img


class FakeDisplay:
    """Test double of a Display: each poll runs the next scripted list of (method, action)."""

    name = "fake"

    def __init__(self, script=()):
        self.script = list(script)
        self.presented = []
        self.closed = False
        self.fullscreen = False
        self.window_size = (128, 72)

    def poll(self, sink):
        if self.script:
            for method, *arg in self.script.pop(0):
                getattr(sink, method)(*arg)

    def present(self, frame, blocks=()):
        self.presented.append((frame, tuple(blocks)))

    def set_fullscreen(self, on):
        self.fullscreen = on


def make_app(world=None, script=(), cost=0.0, **kw):
    clock = FakeClock()
    app = GameApp(world if world is not None else World(3), FakeDisplay(script),
                  DotRenderer(clock=clock, cost=cost), clock=clock, sleep=clock.advance,
                  best_score_path=kw.pop("best_score_path", False), **kw)
    return app, clock


# -- FixedStepScheduler ---------------------------------------------------------------------------

def test_scheduler_hands_out_one_tick_per_dt():
    clock = FakeClock()
    s = FixedStepScheduler(DT, 8, clock)
    assert s.steps_due() == 0
    clock.advance(DT * 0.5)
    assert s.steps_due() == 0
    clock.advance(DT * 0.6)
    assert s.steps_due() == 1
    assert s.steps_due() == 0                     # asking again: nothing new
    clock.advance(DT * 3)
    assert s.steps_due() == 3
    assert s.dropped == 0
    assert 0.0 < s.time_until_next() <= DT


def test_scheduler_does_not_drift_over_many_frames():
    clock = FakeClock(0.0)
    s = FixedStepScheduler(DT, 8, clock)
    total = 0
    for _ in range(6000):                         # 100 s of uneven frames, 7 ms .. 40 ms
        clock.advance(0.007 + 0.033 * ((_ * 7919) % 100) / 100)
        total += s.steps_due()
    assert s.dropped == 0
    assert total == int(clock.t / DT)             # exactly the ticks due by now


def test_scheduler_caps_catch_up_and_drops_the_backlog():
    clock = FakeClock()
    s = FixedStepScheduler(DT, MAX_CATCH_UP_STEPS, clock)
    clock.advance(1.0 + DT / 2)                   # a one-second hitch: 60 ticks due
    assert s.steps_due() == MAX_CATCH_UP_STEPS
    assert s.dropped == 60 - MAX_CATCH_UP_STEPS
    assert s.steps_due() == 0                     # the backlog is gone, not carried over
    assert s.time_until_next() == pytest.approx(DT)
    clock.advance(DT)
    assert s.steps_due() == 1                     # and the schedule goes on normally


def test_scheduler_pause_resume_has_no_burst():
    clock = FakeClock()
    s = FixedStepScheduler(DT, 8, clock)
    clock.advance(DT * 2.5)
    assert s.steps_due() == 2
    s.pause()
    clock.advance(5.0)
    assert s.steps_due() == 0
    s.resume()
    assert s.steps_due() == 0
    clock.advance(DT * 1.01)
    assert s.steps_due() == 1
    assert s.dropped == 0


def test_scheduler_rejects_bad_arguments():
    with pytest.raises(ValueError):
        FixedStepScheduler(0.0, 8)
    with pytest.raises(ValueError):
        FixedStepScheduler(DT, 0)


def test_rate_meter():
    m = RateMeter(1.0)
    for i in range(120):
        m.add(i / 60)                              # 60 per second for 2 s
    assert m.rate(119 / 60) == pytest.approx(60, rel=0.05)
    assert m.rate(10.0) == 0.0


# -- InputLatch -----------------------------------------------------------------------------------

def bits_of(latch, n):
    return [latch.next_tick_input().to_bits() for _ in range(n)]


def test_tap_of_fire_between_ticks_fires_once():
    latch = InputLatch()
    latch.press("fire")
    latch.release("fire")
    assert bits_of(latch, 3) == [BIT_FIRE, 0, 0]


def test_two_taps_between_ticks_fire_twice_with_a_gap():
    latch = InputLatch()
    for _ in range(2):
        latch.press("fire")
        latch.release("fire")
    assert bits_of(latch, 5) == [BIT_FIRE, 0, BIT_FIRE, 0, 0]


def test_held_fire_is_one_edge_and_repeats_are_ignored():
    latch = InputLatch()
    latch.press("fire")
    assert bits_of(latch, 2) == [BIT_FIRE, BIT_FIRE]
    latch.press("fire")                           # auto-repeat while held: not a new press
    assert bits_of(latch, 2) == [BIT_FIRE, BIT_FIRE]
    latch.release("fire")
    assert bits_of(latch, 1) == [0]


def test_release_and_press_again_between_ticks_gets_a_released_tick_first():
    latch = InputLatch()
    latch.press("fire")
    assert bits_of(latch, 1) == [BIT_FIRE]
    latch.release("fire")
    latch.press("fire")                           # both before the next tick
    assert bits_of(latch, 3) == [0, BIT_FIRE, BIT_FIRE]


def test_pending_presses_are_capped():
    latch = InputLatch()
    for _ in range(20):
        latch.press("restart")
        latch.release("restart")
    seq = bits_of(latch, 4 * InputLatch.MAX_PENDING)
    assert seq.count(BIT_RESTART) == InputLatch.MAX_PENDING


def test_movement_tap_shorter_than_a_tick_moves_one_tick():
    latch = InputLatch()
    latch.press("left")
    latch.release("left")
    assert bits_of(latch, 2) == [BIT_LEFT, 0]
    latch.press("up")
    latch.press("right")
    assert bits_of(latch, 2) == [BIT_UP | BIT_RIGHT] * 2
    latch.release("up")
    assert bits_of(latch, 1) == [BIT_RIGHT]
    latch.press("down")
    latch.release_all()
    assert bits_of(latch, 2) == [BIT_DOWN, 0]     # the tap before release_all still counts


def test_drop_pending_forgets_taps_but_not_held_keys():
    latch = InputLatch()
    latch.press("fire")
    latch.release("fire")
    latch.press("left")
    latch.drop_pending()
    assert bits_of(latch, 1) == [BIT_LEFT]


def test_latch_rejects_unknown_actions():
    with pytest.raises(ValueError):
        InputLatch().press("pause")


def test_latched_tap_really_fires_in_the_world():
    world = World(5)
    latch = InputLatch()
    latch.press("fire")
    latch.release("fire")
    fired = 0
    for _ in range(10):
        world.step(latch.next_tick_input())
        fired += bool(world.events & 1)
    assert fired == 1 and int(world.las_active.sum()) == 1


# -- GameApp: the loop ----------------------------------------------------------------------------

def test_fast_renderer_runs_one_tick_per_frame_at_60hz():
    app, clock = make_app()
    app.run_frame()
    start = clock.t
    for _ in range(120):
        assert app.run_frame()
    elapsed = clock.t - start
    assert abs(app.world.tick - elapsed / DT) <= 1
    assert app.scheduler.dropped == 0
    # never more renders than ticks (+ the first frame): nothing is drawn twice for nothing
    assert app.renderer.calls <= app.world.tick + 1


def test_slow_renderer_catches_up_in_fixed_steps():
    app, clock = make_app(cost=0.05)              # 20 fps: 3 ticks per frame on average
    app.run_frame()                               # (the clock starts after the first frame)
    start = clock.t
    for _ in range(60):
        app.run_frame()
    elapsed = clock.t - start
    # the game time keeps up with real time (behind by at most the last frame: 3 ticks + 1)
    assert abs(app.world.tick - elapsed / DT) <= 4
    assert app.scheduler.dropped == 0
    assert app.renderer.calls == 61


def test_very_slow_renderer_is_capped_and_drops_backlog():
    app, clock = make_app(cost=0.5)               # 2 fps: 30 ticks due per frame
    app.run_frame()
    for _ in range(10):
        app.run_frame()
    assert app.world.tick <= 10 * MAX_CATCH_UP_STEPS
    assert app.world.tick >= 9 * MAX_CATCH_UP_STEPS
    assert app.scheduler.dropped > 0


def test_tap_within_one_poll_fires():
    script = [[], [("press", "fire"), ("release", "fire")]]
    app, clock = make_app(script=script)
    for _ in range(6):
        app.run_frame()
    assert app.lasers_fired == 1
    assert int(app.world.las_active.sum()) == 1


def test_held_arrow_moves_ship_right():
    app, clock = make_app(script=[[("press", "right")]])
    for _ in range(31):
        app.run_frame()
    x_held = app.world.ship_pos[0]
    assert x_held == pytest.approx(8.5 * app.world.tick * DT, abs=1e-9)
    app.release("right")
    for _ in range(10):
        app.run_frame()
    assert app.world.ship_pos[0] == x_held


def test_pause_stops_ticks_and_shows_pause_screen():
    app, clock = make_app(script=[[], [("press", "pause")]])
    app.run_frame()
    app.run_frame()
    tick = app.world.tick
    for _ in range(30):
        app.run_frame()
    assert app.world.tick == tick
    assert any(b.key == "screen" and b.lines[0] == "PAUSED" for b in app.overlay_blocks())
    app.press("fire")                              # pressed during the pause: dropped
    app.release("fire")
    app.press("pause")
    for _ in range(5):
        app.run_frame()
    assert 1 <= app.world.tick - tick <= 6         # no burst after the pause
    assert app.lasers_fired == 0


def test_commands_quit_stats_fullscreen():
    app, clock = make_app()
    app.run_frame()
    app.press("stats")
    blocks = app.overlay_blocks()
    assert blocks and blocks[0].key == "stats" and "fps" in blocks[0].lines[0]
    app.press("fullscreen")
    assert app.display.fullscreen is True
    app.press("quit")
    assert app.run_frame() is False
    assert app.run() == 0


def test_stats_overlay_lists_the_renderer_passes():
    from softgfx.profiler import Profiler
    app, clock = make_app()
    prof = Profiler(keep_frames=1)
    prof.begin_frame()
    with prof.section("shadow"):
        pass
    prof.end_frame()
    app.renderer.profiler = prof
    app.show_stats = True
    lines = app.overlay_blocks()[0].lines
    assert any(line.strip().startswith("shadow") and line.endswith("ms") for line in lines)


def force_ship_hit(world):
    """Put a faded-in asteroid in the ship's hit sphere (slot 0)."""
    world.ast_active[0] = True
    world.ast_alpha[0] = 1.0
    world.ast_pos[0] = (world.ship_pos[0], world.ship_pos[1] + SHIP_HIT_OFFSET_Y,
                        world.ship_pos[2] + SHIP_HIT_OFFSET_Z)


def test_game_over_saves_best_score_and_shows_it(tmp_path):
    path = tmp_path / "best.json"
    world = World(7, best_score=2)
    app, clock = make_app(world=world, best_score_path=path)
    world.score = 5
    for _ in range(3):
        force_ship_hit(world)
        app.tick(1)
    assert world.game_over
    assert load_best_score(path) == 5
    screen = [b for b in app.overlay_blocks() if b.key == "screen"][0]
    assert screen.lines[0] == "GAME OVER"
    assert "Score 5" in screen.lines and any(line.startswith("Best 5") and "new best" in line
                                             for line in screen.lines)
    app.press("restart")                          # R starts a new round
    app.release("restart")
    app.tick(1)
    assert not world.game_over and world.round_number == 2


def test_no_save_when_best_not_beaten(tmp_path):
    path = tmp_path / "best.json"
    world = World(7, best_score=9)
    app, clock = make_app(world=world, best_score_path=path)
    world.score = 5
    for _ in range(3):
        force_ship_hit(world)
        app.tick(1)
    assert world.game_over and not path.exists()
    screen = [b for b in app.overlay_blocks() if b.key == "screen"][0]
    assert "Best 9" in screen.lines


def test_recording_replays_to_the_same_world(tmp_path):
    path = tmp_path / "r.sfr"
    world = World(11)
    rec = ReplayWriter(path, 11)
    script = [[("press", "left")], [], [("press", "fire"), ("release", "fire")], [],
              [("release", "left"), ("press", "up")], [], [("press", "fire")]]
    app, clock = make_app(world=world, script=script, recorder=rec)
    for _ in range(40):
        app.run_frame()
    app.press("quit")
    app.run()                                     # closes the recorder
    replay = load_replay(path)
    assert replay.tick_count == world.tick
    assert world_state_digest(simulate_replay(replay)) == world_state_digest(world)


def test_replay_drives_the_world_and_ignores_keys(tmp_path):
    path = tmp_path / "r.sfr"
    with ReplayWriter(path, 4) as rec:
        for i in range(30):
            bits = (BIT_RIGHT if i < 20 else 0) | (BIT_FIRE if i == 5 else 0)
            rec.record(TickInput.from_bits(bits))
    replay = load_replay(path)
    app, clock = make_app(world=World(4), replay=replay, script=[[("press", "left")]])
    for _ in range(60):
        app.run_frame()
    assert app.replay_finished and app.world.tick == 30
    assert world_state_digest(app.world) == world_state_digest(simulate_replay(replay))
    assert [b for b in app.overlay_blocks() if b.key == "screen"][0].lines[0] == "END OF REPLAY"


def test_debug_state_file(tmp_path):
    path = tmp_path / "state.json"
    app, clock = make_app(script=[[("press", "right")]], debug_state_path=path)
    for _ in range(10):
        app.run_frame()
    app.press("quit")
    app.run()
    state = json.loads(path.read_text())
    assert state["exiting"] is True and state["display"] == "fake"
    assert state["tick"] == app.world.tick and state["ship_pos"][0] > 0


def test_parse_size():
    assert parse_size("518x292") == (518, 292)
    assert parse_size("64X36") == (64, 36)
    import argparse
    for bad in ("518", "0x10", "ax3", "10x-3", "99999x10", "1x2x3"):
        with pytest.raises(argparse.ArgumentTypeError):
            parse_size(bad)
    assert DEFAULT_INTERNAL_SIZE[0] > DEFAULT_INTERNAL_SIZE[1]


def test_text_block_layout_fits_the_picture():
    from game.overlay import block_layout, game_over_block, stats_block
    for block in (game_over_block(3, 7, new_best=False),
                  stats_block(fps=30, tick_rate=60, render_ms=20, present_ms=3,
                              sections={"a": 1.0}, internal_size=(518, 292),
                              window_size=(1036, 583), display_name="tk", dropped_ticks=0,
                              tick=9)):
        assert isinstance(block, TextBlock)
        placed = block_layout(block, 1036, 583)
        assert len(placed) == len(block.lines)
        assert all(0 <= y and y + h <= 583 for _, y, h in placed)
        ys = [y for _, y, _ in placed]
        assert ys == sorted(ys)


def test_real_renderer_only_reads_the_world():
    from game.render import GameRenderer      # (an import error fails the test: never a skip)
    from game.sim import Autopilot
    world, pilot = World(2), Autopilot(2)
    for _ in range(90):
        world.step(pilot.decide(world))
    before = world_state_digest(world)
    frame = GameRenderer(48, 27).render(world)
    assert world_state_digest(world) == before
    assert frame.shape == (27, 48, 3) and frame.dtype == np.uint8 and frame.flags.c_contiguous


def test_slow_first_frame_is_not_caught_up():
    app, clock = make_app()
    app.renderer.cost = 30.0                      # the first render waits for the JIT
    app.run_frame()
    app.renderer.cost = 0.0
    for _ in range(5):
        app.run_frame()
    assert app.scheduler.dropped == 0 and 1 <= app.world.tick <= 6


class RecordingRenderer(DotRenderer):
    """DotRenderer that also notes each world it was given: its identity and tick."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self.worlds = []

    def render(self, world):
        self.worlds.append((id(world), int(world.tick), world_state_digest(world)))
        return super().render(world)


def test_warm_up_renders_a_scratch_world_and_then_starts_the_clock():
    from game.warm_up import WARM_UP_TICKS
    clock = FakeClock()
    world = World(3)
    before = world_state_digest(world)
    renderer = RecordingRenderer(clock=clock, cost=0.4)     # slow renders: the cache loading
    app = GameApp(world, FakeDisplay(), renderer, clock=clock, sleep=clock.advance,
                  best_score_path=False, warm_up_renders=3)
    app.warm_up()
    assert world_state_digest(world) == before and renderer.calls == 3
    scratch = [w for w in renderer.worlds]
    assert all(i != id(world) for i, _, _ in scratch)      # never the game's own world
    assert [t for _, t, _ in scratch] == [0, WARM_UP_TICKS, 2 * WARM_UP_TICKS]
    assert scratch[0][2] == before                         # it starts like the game's world
    assert len({d for _, _, d in scratch}) == 3            # and every frame differs
    renderer.cost = 0.0
    app.run_frame()                                        # 1.2 s went by: no tick is owed
    assert app.world.tick == 0 and app.scheduler.dropped == 0 and app.frames_presented == 1
    assert renderer.worlds[-1][0] == id(world)


def test_warm_up_is_off_by_default_and_stops_when_closing():
    app, _ = make_app()
    app.warm_up()
    assert app.renderer.calls == 0
    app, _ = make_app(warm_up_renders=3)
    app.request_close()
    app.warm_up()
    assert app.renderer.calls == 0


def test_the_window_warms_up_before_playing(monkeypatch):
    import game.display
    from game.cli import main
    from game.warm_up import WARM_UP_RENDERS
    made = []

    class ClosingDisplay(FakeDisplay):
        def poll(self, sink):
            sink.request_close()                 # Esc at the first poll

        def close(self):
            self.closed = True

    def factory(width, height, **kw):
        made.append(RecordingRenderer(width=width, height=height))
        return made[-1]

    import softgfx.jit
    frozen_after = []    # how many frames had been rendered when the loaded objects were frozen
    monkeypatch.setattr(softgfx.jit, "freeze_loaded_objects", lambda: frozen_after.append(len(made[0].worlds)))
    monkeypatch.setattr(game.display, "display_server_available", lambda: True)
    monkeypatch.setattr(game.display, "open_display", lambda *a, **kw: ClosingDisplay())
    assert main(["--seed", "5", "--internal-size", "64x36"], renderer_factory=factory) == 0
    assert WARM_UP_RENDERS >= 2 and len(made[0].worlds) == WARM_UP_RENDERS
    assert frozen_after == [WARM_UP_RENDERS]     # once, after the warm-up, before playing


def test_the_renderer_takes_its_choices_and_defaults_from_the_settings():
    from game.cli import build_parser
    from game.render import RenderOptions
    from game.settings import BLOOM_LEVELS, DEBUG_VIEWS, FXAA_MODES
    defaults = RenderOptions()
    assert (defaults.debug_view, defaults.fxaa, defaults.bloom_levels) == (
        DEBUG_VIEWS[0], FXAA_MODES[0], BLOOM_LEVELS[0])
    for view in DEBUG_VIEWS:
        RenderOptions(debug_view=view)
    for mode in FXAA_MODES:
        RenderOptions(fxaa=mode)
    for bad in ({"debug_view": "depth"}, {"fxaa": "smaa"}):
        with pytest.raises(ValueError):
            RenderOptions(**bad)
    args = build_parser().parse_args([])         # the command line's defaults are the same
    assert (args.debug_view, args.fxaa, args.bloom_levels) == (
        DEBUG_VIEWS[0], FXAA_MODES[0], BLOOM_LEVELS[0])


def test_render_options_from_flags(tmp_path):
    from game.cli import build_parser
    from game.renderer_setup import ModelFileError, render_options
    p = build_parser()
    assert render_options(p.parse_args([])) == {}
    opts = render_options(p.parse_args(["--fxaa", "console", "--bloom-levels", "1", "--no-shadows",
                                        "--debug-view", "normals"]))
    assert opts == {"fxaa": "console", "bloom_levels": 1, "shadows": False, "debug_view": "normals"}
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 2 x\n")
    with pytest.raises(ModelFileError, match="bad.obj:2"):
        render_options(p.parse_args(["--ship-obj", str(bad)]))
