"""bench --window: the flight as a replay, the game's frame log read back and summarized."""

from __future__ import annotations

import subprocess

import pytest

from bench import cli
from bench.window import measure_window, read_frame_log, summarize, write_flight_replay
from game.frame_log import FrameLog, FrameRecord
from game.replay import load_replay, simulate_replay, world_state_digest


def test_the_flight_replay_replays_the_benchmark_flight(tmp_path):
    from game.flight import fly
    path = tmp_path / "flight.rec"
    assert write_flight_replay(path, 2.0) == 120
    replay = load_replay(path)
    assert replay.tick_count == 120 and replay.endless
    for world in fly(ticks=120):
        pass
    assert world_state_digest(simulate_replay(replay)) == world_state_digest(world)


def _record(frame, tick, ticks, work, overlap=0.0):
    return FrameRecord(frame=frame, tick=tick, ticks=ticks, at=frame / 60, poll_ms=0.1,
                       tick_ms=0.1, render_ms=work, present_ms=5.0, overlap_ms=overlap)


def test_the_frame_log_is_read_back_and_summarized(tmp_path):
    path = tmp_path / "frames.csv"
    records = [_record(1, 4, 4, 30.0), _record(2, 5, 1, 10.0, 4.5), _record(3, 7, 2, 12.0, 5.0)]
    with open(path, "w", newline="") as f:
        log = FrameLog(1 / 60, stream=f)
        for r in records:
            log.add(r)
    back = read_frame_log(path)
    assert [(r.frame, r.tick, r.ticks) for r in back] == [(1, 4, 4), (2, 5, 1), (3, 7, 2)]
    assert back[1].overlap_ms == pytest.approx(4.5) and back[2].render_ms == pytest.approx(12.0)
    s = summarize(back, ticks=7)
    assert s["frames"] == 3 and s["ticks"] == 7 and s["ticks_shown"] == 3
    assert s["overlap_ms"] == pytest.approx(4.5)
    assert s["missed_ticks_over_budget"] + s["missed_ticks_elsewhere"] == 1   # the frame with 2


def test_measure_window_runs_the_game_on_the_replay(tmp_path):
    seen = {}

    def runner(command, **kw):
        seen["command"] = command
        log_path = command[command.index("--frame-log") + 1]
        replay = load_replay(command[command.index("--replay") + 1])
        with open(log_path, "w", newline="") as f:
            log = FrameLog(1 / 60, stream=f)
            for t in range(1, replay.tick_count + 1):
                log.add(_record(t, t, 1, 8.0))
        return subprocess.CompletedProcess(command, 0, "", "")

    s = measure_window(0.5, runner=runner)
    assert "--exit-at-end" in seen["command"] and seen["command"][1:3] == ["-m", "game"]
    assert s["ticks"] == 30 and s["ticks_shown"] == 30 and s["frames"] == 30
    assert s["missed_ticks_over_budget"] == 0 and s["fps"] == pytest.approx(60.0)

    def failing(command, **kw):
        return subprocess.CompletedProcess(command, 2, "", "spaceflight: no display\n")
    with pytest.raises(RuntimeError, match="status 2: spaceflight: no display"):
        measure_window(0.5, runner=failing)


def test_window_needs_a_display(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert cli.main(["--window", "5", "--sizes", "32x18", "--frames", "1", "--no-jit", "-q"]) == 2
    err = capsys.readouterr().err
    assert "--window needs a display" in err and "xvfb-run" in err
    assert cli.main(["--window", "-1"]) == 2


def test_exit_at_end_needs_a_replay_in_a_window(capsys):
    from game.cli import main
    with pytest.raises(SystemExit):
        main(["--exit-at-end"])
    assert "--exit-at-end is for a --replay" in capsys.readouterr().err


def test_the_loop_ends_once_the_replay_is_shown(tmp_path):
    from test_app import DotRenderer, FakeClock, FakeDisplay

    from game.window_loop import GameApp
    from game.sim import World
    path = tmp_path / "flight.rec"
    write_flight_replay(path, 0.25)                  # 15 ticks
    replay = load_replay(path)
    clock = FakeClock()
    app = GameApp(World(replay.seed, endless=True), FakeDisplay(), DotRenderer(clock=clock),
                  replay=replay, clock=clock, sleep=clock.advance, best_score_path=False,
                  exit_at_replay_end=True, render_thread=True)
    try:
        loops = 0
        while app.run_frame():
            loops += 1
            assert loops < 100
    finally:
        app.renders.close()
    assert app.world.tick == 15 and app.replay_finished
    # every frame rendered was shown (and the end-of-replay text once more, over the last)
    assert app.frames_presented == app.renderer.calls
    assert app.display.presented[-1][0] is app.frame
