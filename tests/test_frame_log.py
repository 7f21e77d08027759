"""game.frame_log: where the window's frames and missed ticks go (fake clocks, no window)."""

from __future__ import annotations

import csv

import pytest

from game.cli import build_parser, check_args
from game.frame_log import COLUMNS, FrameLog, FrameRecord
from game.sim import DT, World
from game.window_loop import GameApp

from test_app import DotRenderer, FakeClock, FakeDisplay


def record(frame, ticks, work_ms, at=None):
    return FrameRecord(frame=frame, tick=frame, ticks=ticks, at=frame * DT if at is None else at,
                       poll_ms=0.0, tick_ms=0.0, render_ms=work_ms, present_ms=0.0)


def test_missed_ticks_go_to_the_frame_before():
    log = FrameLog(DT)
    log.add(record(1, 3, 5.0))          # the first frame: nothing before it to blame
    log.add(record(2, 1, 30.0))         # on time, but itself over budget
    log.add(record(3, 2, 5.0))          # one tick missed after a frame over budget
    log.add(record(4, 4, 5.0))          # three missed after a frame done in time: elsewhere
    log.add(record(5, 1, 5.0))
    s = log.summary()
    assert (s["frames"], s["over_budget_frames"]) == (5, 1)
    assert s["missed_ticks_over_budget"] == 1
    assert s["missed_ticks_elsewhere"] == 3
    assert s["render_ms"]["median"] == 5.0
    assert "1 after a frame over budget, 3 while" in log.summary_line()


def test_sixty_fps_when_nothing_is_missed():
    log = FrameLog(DT)
    for k in range(1, 121):
        log.add(record(k, 1, 10.0))
    s = log.summary()
    assert s["fps"] == pytest.approx(60.0)
    assert s["shown_share"] == 1.0
    assert s["missed_ticks_over_budget"] == s["missed_ticks_elsewhere"] == 0


def test_keep_bounds_the_records_but_not_the_counts():
    log = FrameLog(DT, keep=10)
    for k in range(1, 101):
        log.add(record(k, 2 if k % 10 == 0 else 1, 20.0 if k % 10 == 9 else 5.0))
    assert len(log.records) == 10 and log.records[-1].frame == 100
    assert log.frames == 100 and log.missed_over_budget == 10


def test_bad_tick_or_keep():
    with pytest.raises(ValueError):
        FrameLog(0.0)
    with pytest.raises(ValueError):
        FrameLog(DT, keep=-1)


def test_the_summary_covers_frames_no_longer_kept():
    kept, everything = FrameLog(DT, keep=0), FrameLog(DT)
    for k in range(1, 101):
        r = record(k, 2 if k % 25 == 0 else 1, float(k))
        kept.add(r)
        everything.add(r)
    assert kept.records == [] and len(everything.records) == 100
    assert kept.summary() == everything.summary()
    s = kept.summary()
    assert s["work_ms"]["median"] == pytest.approx(50.5) and s["frames"] == 100
    assert s["shown_share"] == pytest.approx(99 / 103)


def test_rows_stream_to_the_file_as_frames_come(tmp_path):
    path = tmp_path / "frames.csv"
    with open(path, "w", newline="") as f:
        log = FrameLog(DT, keep=0, stream=f)
        log.add(record(1, 1, 4.0))
        log.add(record(2, 3, 6.5))
        log.flush()
        rows = list(csv.reader(path.open()))             # readable before the log is closed
        assert tuple(rows[0]) == COLUMNS and len(rows) == 3
        assert [int(r[COLUMNS.index("ticks")]) for r in rows[1:]] == [1, 3]
        assert float(rows[2][COLUMNS.index("work_ms")]) == pytest.approx(6.5)
        other = tmp_path / "kept.csv"
        FrameLog(DT).write_csv(other)
        assert list(csv.reader(other.open())) == [list(COLUMNS)]


def test_csv_has_every_column(tmp_path):
    log = FrameLog(DT)
    for k in range(1, 4):
        log.add(record(k, 1, 4.0))
    path = tmp_path / "frames.csv"
    log.write_csv(path)
    rows = list(csv.reader(path.open()))
    assert tuple(rows[0]) == COLUMNS and len(rows) == 4
    assert float(rows[1][COLUMNS.index("work_ms")]) == pytest.approx(4.0)


def run_app(cost, oversleep=0.0, frames=60):
    clock = FakeClock()
    log = FrameLog(DT)

    def sleep(s):
        clock.advance(s + oversleep)

    app = GameApp(World(3), FakeDisplay(), DotRenderer(clock=clock, cost=cost), clock=clock,
                  sleep=sleep, best_score_path=False, frame_log=log)
    for _ in range(frames):
        app.run_frame()
    return app, log


def test_the_loop_records_each_frame_shown():
    app, log = run_app(cost=0.004)
    assert log.frames == app.frames_presented > 30
    assert [r.frame for r in log.records] == list(range(1, log.frames + 1))
    assert all(abs(r.render_ms - 4.0) < 1e-6 for r in log.records)
    assert log.missed_over_budget == log.missed_elsewhere == 0
    assert log.records[-1].tick == app.world.tick


def test_a_slow_renderer_misses_ticks_over_budget():
    app, log = run_app(cost=0.025)
    assert log.over_budget_frames >= log.frames - 1
    assert log.missed_over_budget > 0 and log.missed_elsewhere == 0


def test_an_oversleeping_loop_misses_ticks_elsewhere():
    app, log = run_app(cost=0.004, oversleep=0.020)
    assert log.over_budget_frames == 0
    assert log.missed_elsewhere > 0 and log.missed_over_budget == 0


def test_frame_log_is_for_the_window():
    parser = build_parser()
    args = parser.parse_args(["--headless", "--frames", "2", "--out", "x.png", "--frame-log", "f.csv"])
    with pytest.raises(SystemExit):
        check_args(parser, args)
