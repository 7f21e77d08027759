"""Tests of the benchmark CLI (`python -m bench`): its outputs' formats and its bookkeeping.

Tiny sizes and two or three frames; no test asserts how fast anything is. One benchmark run
(in-process, every output on) is shared by most tests; one run goes through the default
subprocess-per-thread-count path; the cold JIT compile is marked slow.
"""
from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench import cli
from bench.compare import compare_runs
from bench.profiler import PassProfiler
from bench.stats import fit_line, summarize
from bench.traffic import frame_bytes

ROOT = Path(__file__).resolve().parent.parent
PASSES = ("shadow", "main", "hologram", "bloom", "composite")
# Warm-up 3: the shade cache fills on a draw's second frame and serves it from the third, so with a
# cold numba cache those kernels compile before the measured frames, not inside them.
TINY = ["--sizes", "96x54", "--frames", "2", "--warmup", "3", "--no-jit", "-q"]
SWEEP = ["--sweep", "--sweep-sizes", "64x36,96x54", "--sweep-subdivisions", "1,2", "--sweep-asteroids", "4,6",
         "--sweep-frames", "1", "--sweep-warmup", "1"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    """One in-process run at 96x54 with 1 and 2 threads, every output written, and a tiny sweep."""
    d = tmp_path_factory.mktemp("bench")
    paths = {k: d / name for k, name in (("json", "run.json"), ("trace", "run.trace.json"), ("chart", "run.png"))}
    argv = [*TINY, "--threads", "1,2", "--in-process", "--json", str(paths["json"]), "--trace",
            str(paths["trace"]), "--chart", str(paths["chart"]), *SWEEP]
    code = cli.main(argv)
    assert code == 0
    doc = json.loads(paths["json"].read_text())
    return {"dir": d, "paths": paths, "doc": doc, "sweep_chart": d / "run_sweep.png"}


# ------------------------------------------------------------------------------------ the JSON

def test_json_has_every_field(full_run):
    doc = full_run["doc"]
    for key in ("schema", "created_utc", "command", "settings", "machine", "runs", "scaling", "jit", "sweep",
                "compare"):
        assert key in doc, key
    (scaling,) = doc["scaling"]
    assert (scaling["preset"], scaling["width"], scaling["height"], scaling["threads"]) == ("full", 96, 54, 2)
    for key in ("frame_speedup", "kernel_speedup", "python_speedup", "python_share_1t", "ceiling",
                "convert_speedup", "compute_speedup", "throughput_speedup"):
        assert scaling[key] > 0, key
    assert 1.0 <= scaling["ceiling"] <= 2.0
    m = doc["machine"]
    for key in ("cpu_model", "cpu_count", "usable_cores", "python", "numpy", "numba", "numba_threading_layer",
                "platform"):
        assert m.get(key) not in (None, ""), key
    assert m["numpy"] == np.__version__
    s = doc["settings"]
    assert s["frames"] == 2 and s["warmup"] == 3 and s["sizes"] == [[96, 54]] and s["threads"] == [1, 2]
    assert s["flight"]["seed"] == 7
    assert doc["jit"] is None  # --no-jit
    assert [(r["threads"], r["width"], r["height"], r["preset"]) for r in doc["runs"]] == [
        (1, 96, 54, "full"), (2, 96, 54, "full")]
    for run in doc["runs"]:
        assert run["numba"]["threads"] == run["threads"]
        summ = run["summary"]
        for p in PASSES:
            assert set(summ["passes"][p]) >= {"median", "p95"}
            assert summ["passes"][p]["n"] == 2
        for key in ("frame", "outside_passes", "python", "kernel", "convert_alone", "compute_alone",
                    "throughput_alone"):
            assert summ[key]["median"] is not None and summ[key]["p95"] is not None, key
        assert set(summ["composite_split"]) == {"luma", "fused", "python"}
        assert summ["fps"]["at_median"] == pytest.approx(1000.0 / summ["frame"]["median"])
        for stage in ("vertex", "setup", "binning", "raster", "fragment", "merge"):
            assert stage in summ["stages"], stage
        w = run["work"]
        for key in ("triangles_submitted", "triangles_culled", "triangles_clipped", "triangles_rasterized",
                    "pixels_shaded", "pixels_cached", "overdraw", "shading_rate", "bytes_touched",
                    "bytes_by_pass"):
            assert w[key] is not None, key
        assert w["triangles_submitted"] > w["triangles_rasterized"] > 0
        assert len(run["frame_ms"]) == 2 and len(run["per_frame"]) == 2
        assert run["cpu_load"]["wall_s"] > 0
        assert run["options"]["shadow_size"] == 1024 and run["options"]["fxaa"] == "quality"
        assert run["options"]["bloom_levels"] == 0 and run["options"]["bloom_iterations"] == 3


def test_pass_counters_add_up_to_the_frame(full_run):
    """Every draw happens inside a pass: the per-pass counters sum to the frame's counters."""
    for run in full_run["doc"]["runs"]:
        for fr in run["per_frame"]:
            for name, total in fr["counters"].items():
                assert sum(pc.get(name, 0) for pc in fr["pass_counters"].values()) == total, name
            shaded = sum(n for per_pass in fr["shaded"].values() for n in per_pass.values())
            assert shaded == fr["counters"]["pixels_shaded"]
            assert "?" not in fr["shaded"] and not any(k.startswith("?") for v in fr["shaded"].values() for k in v)
            pixels = run["width"] * run["height"]
            passed = fr["pass_counters"]["main"]["fragments_passed"] + fr["pass_counters"]["hologram"]["fragments_passed"]
            assert 0 < passed and pixels > 0


def test_time_splits_add_up(full_run):
    """Bookkeeping identities of each frame's figures (not a statement about speed)."""
    for run in full_run["doc"]["runs"]:
        for fr in run["per_frame"]:
            f = fr["frame_ms"]
            assert sum(fr["passes"].values()) + fr["outside_passes_ms"] == pytest.approx(f)
            assert fr["kernel_ms"] + fr["python_ms"] == pytest.approx(f)
            assert fr["kernel_ms"] + sum(fr["python_split"].values()) == pytest.approx(f)
            assert sum(fr["kernel_ms_by_pass"].values()) == pytest.approx(fr["kernel_ms"])
            assert sum(fr["python_ms_by_pass"].values()) == pytest.approx(fr["python_ms"])
            assert sum(fr["composite_split"].values()) == pytest.approx(fr["passes"]["composite"])
            assert fr["composite_split"]["fused"] > 0 and fr["composite_split"]["luma"] > 0
            assert sum(k["calls"] for k in fr["kernels"].values()) > 20
            assert fr["kernel_calls"] == sum(k["calls"] for k in fr["kernels"].values())
            assert sum(fr["kernel_calls_by_pass"].values()) == fr["kernel_calls"]
            assert fr["kernel_calls_by_pass"]["shadow"] > 0 and fr["kernel_calls_by_pass"]["main"] > 0


def test_the_table_counts_the_kernel_calls(full_run):
    from bench.report import main_tables
    lines = main_tables(full_run["doc"]).splitlines()
    i = next(k for k, line in enumerate(lines) if line.strip().startswith("kernel calls (from Python)"))
    run = full_run["doc"]["runs"][0]
    assert lines[i].split()[-2] == f"{run['work']['kernel_calls']:,.0f}"
    assert lines[i + 1].strip().startswith("in shadow")


def test_flight_shows_every_effect(full_run):
    for fr in full_run["doc"]["runs"][0]["per_frame"]:
        world = fr["world"]
        assert world["lasers"] >= 1 and world["explosions"] >= 1 and world["asteroids"] >= 3 and world["score"] >= 1
        assert fr["counters"]["draws"] > 10


def test_the_full_preset_redraws_only_the_damage(full_run):
    """What the bench does around a frame (its 8-bit reference among them) writes nothing to the
    renderer's targets: the full preset's frames keep what did not change."""
    for fr in full_run["doc"]["runs"][0]["per_frame"]:
        c = fr["counters"]
        assert 0 < c["damaged_blocks"] < c["screen_blocks"]


def test_thread_counts_render_the_same_work(full_run):
    a, b = full_run["doc"]["runs"]
    assert [f["counters"] for f in a["per_frame"]] == [f["counters"] for f in b["per_frame"]]


def test_printed_table_has_the_thread_scaling(full_run):
    from bench.report import main_tables
    text = main_tables(full_run["doc"])
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("thread scaling"))
    assert "96x54 2t" in lines[i - 1]
    for label in ("frame speed-up", "inside numba kernels", "Python-side share", "ceiling",
                  "8-bit conversion alone", "latency-bound kernel", "throughput-bound kernel"):
        assert any(line.strip().startswith(label) and line.rstrip().endswith(("x", "%"))
                   for line in lines[i:i + 10]), label
    j = next(k for k, line in enumerate(lines) if line.startswith("96x54, 2 threads: the kernels furthest"))
    listed = lines[j + 2:j + 2 + len(full_run["doc"]["scaling"][0]["kernels"])]
    assert len(listed) >= 3 and all(line.split()[0] in full_run["doc"]["runs"][1]["summary"]["kernels"]
                                    for line in listed)


def test_printed_table_names_every_pass(full_run, capsys):
    # The fixture already printed; print the table again from the saved figures.
    from bench import report
    text = report.main_tables(full_run["doc"])
    for word in ("shadow", "main", "hologram", "bloom", "composite", "frame", "fps", "Python-side",
                 "triangles submitted", "overdraw", "bytes", "96x54 1t", "96x54 2t"):
        assert word in text, word


# ----------------------------------------------------------------------------------- the trace

def _x_events(path):
    doc = json.loads(Path(path).read_text())
    assert isinstance(doc, dict) and isinstance(doc["traceEvents"], list)
    return doc, [e for e in doc["traceEvents"] if e["ph"] == "X"]


def test_trace_is_valid_trace_event_json(full_run):
    doc, xs = _x_events(full_run["paths"]["trace"])
    assert xs
    for e in doc["traceEvents"]:
        assert e["ph"] in ("X", "M")
        for key in ("name", "ph", "pid", "tid"):
            assert key in e
        if e["ph"] == "M":
            assert e["name"] in ("process_name", "thread_name") and "name" in e["args"]
    for e in xs:
        for key in ("name", "ph", "ts", "dur", "pid", "tid"):
            assert key in e, key
        assert isinstance(e["name"], str) and isinstance(e["pid"], int) and isinstance(e["tid"], int)
        assert isinstance(e["ts"], (int, float)) and isinstance(e["dur"], (int, float)) and e["dur"] >= 0


def test_trace_slices_nest_one_pass_each_per_frame(full_run):
    doc, xs = _x_events(full_run["paths"]["trace"])
    runs = full_run["doc"]["runs"]
    by_track: dict = {}
    for e in xs:
        by_track.setdefault((e["pid"], e["tid"]), []).append(e)
    assert len(by_track) == len(runs)
    for (pid, _), events in by_track.items():
        run = runs[pid - 1]
        names = [e["name"] for e in events]
        assert names.count("frame") == run["frames"]
        for p in PASSES:
            assert names.count(p) == run["frames"], p
        # Proper nesting: every slice lies inside the slice open before it, or starts after it ends.
        stack = []
        eps = 0.002  # the file rounds to 1 ns
        for e in sorted(events, key=lambda e: (e["ts"], -e["dur"])):
            while stack and e["ts"] >= stack[-1]["ts"] + stack[-1]["dur"] - eps:
                stack.pop()
            if stack:
                parent = stack[-1]
                assert e["ts"] + e["dur"] <= parent["ts"] + parent["dur"] + eps, (e, parent)
            else:
                assert e["name"] == "frame"
            if e["name"] in PASSES:
                assert stack and stack[-1]["name"] == "frame"
            if e.get("cat") == "kernel":
                assert stack, e
            stack.append(e)
        frames = [e for e in events if e["name"] == "frame"]
        assert [f["dur"] / 1000.0 for f in frames] == pytest.approx(run["frame_ms"], abs=1e-5)


# ----------------------------------------------------------------------------------- the charts

def test_charts_are_png(full_run):
    from PIL import Image
    for path in (full_run["paths"]["chart"], full_run["sweep_chart"]):
        data = Path(path).read_bytes()
        assert data[:8] == PNG_MAGIC
        with Image.open(path) as im:
            assert im.format == "PNG" and im.size[0] > 100 and im.size[1] > 100


# ------------------------------------------------------------------------------------ the sweep

def test_sweep_varies_what_it_says(full_run):
    sw = full_run["doc"]["sweep"]
    assert [p["pixels"] for p in sw["pixels"]] == [64 * 36, 96 * 54]
    a4, a6 = sw["asteroids"]
    assert (a4["asteroids"], a6["asteroids"]) == (4, 6)
    # Two more asteroids of 1,280 triangles (subdivision 3), drawn in the main pass (asteroids cast
    # no shadow, as in the original program).
    assert a6["triangles_submitted"] - a4["triangles_submitted"] == 2 * 1280
    s1, s2 = sw["subdivision"]
    per_asteroid_growth = 20 * 4 ** 2 - 20 * 4 ** 1
    diff = s2["triangles_submitted"] - s1["triangles_submitted"]
    assert diff > 0 and diff % per_asteroid_growth == 0
    for key in ("ms_per_mpixel", "ms_per_ktriangle_subdivision", "ms_per_ktriangle_asteroids"):
        assert set(sw["fits"][key]["frame"]) == {"slope", "intercept", "r2"}


def test_crowded_world_reads_through():
    from bench.sweep import CrowdedWorld
    from game.flight import fly
    world = None
    for world in fly(7, 5):
        pass
    crowd = CrowdedWorld(world, 9, seed=1)
    assert crowd.ast_active.shape == (9,) and crowd.ast_pos.shape == (9, 3) and crowd.ast_p.shape == (9, 4)
    assert np.array_equal(crowd.ast_pos[:4], world.ast_pos) and crowd.ast_active[4:].all()
    assert np.all(crowd.ast_alpha[4:] == 1.0)
    assert crowd.ship_pos is world.ship_pos and crowd.score == world.score
    assert CrowdedWorld(world, 4).ast_active.shape == (4,)


# ---------------------------------------------------------------------------------- --compare

def _slower_old(doc, factor_main=0.5):
    old = copy.deepcopy(doc)
    for run in old["runs"]:
        run["summary"]["passes"]["main"]["median"] *= factor_main
    return old


def test_compare_flags_a_slower_pass(full_run, tmp_path, capsys):
    doc = full_run["doc"]
    cmp = compare_runs(doc["runs"], _slower_old(doc)["runs"], threshold=0.10)
    flagged = {(r["config"], r["metric"]) for r in cmp["slower"]}
    assert flagged == {("full/96x54/1t", "main"), ("full/96x54/2t", "main")}
    same = compare_runs(doc["runs"], doc["runs"], threshold=0.10)
    assert not same["slower"] and all(r["ratio"] == pytest.approx(1.0) for r in same["rows"])
    # Through the CLI: flagged in the table; a nonzero status only with --fail-on-slower.
    old_path = tmp_path / "old.json"
    old = _slower_old(doc, 1e-3)  # a thousand times faster: the new run is slower whatever the machine does
    old["runs"] = [r for r in old["runs"] if r["threads"] == 1]
    old_path.write_text(json.dumps(old))
    argv = [*TINY, "--threads", "1", "--in-process", "--compare", str(old_path)]
    capsys.readouterr()
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "SLOWER" in out and "full/96x54/1t" in out
    main_line = next(line for line in out.splitlines() if line.startswith("  main (opaque"))
    assert main_line.rstrip().endswith("!")
    assert cli.main([*argv, "--fail-on-slower"]) == 1


def test_compare_without_old_file_is_a_usage_error(tmp_path, capsys):
    assert cli.main([*TINY, "--fail-on-slower"]) == 2
    assert cli.main([*TINY, "--compare", str(tmp_path / "missing.json")]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    assert cli.main([*TINY, "--compare", str(bad)]) == 2
    assert cli.main([*TINY, "--json", str(tmp_path / "no such folder" / "x.json")]) == 2


# ------------------------------------------------------------------------ arguments and helpers

@pytest.mark.parametrize("argv", [["--sizes", "96"], ["--sizes", "0x54"], ["--threads", "0"], ["--frames", "0"],
                                  ["--preset", "ultra"], ["--threads", "a"], ["--warmup", "-1"]])
def test_bad_arguments_exit_2(argv, capsys):
    assert cli.main([*argv, "--no-jit"]) == 2
    assert "error" in capsys.readouterr().err


def test_parsers():
    assert cli.parse_sizes("806x453, 1152X648") == [(806, 453), (1152, 648)]
    assert cli.parse_threads("1,2,4") == [1, 2, 4]
    assert cli.parse_presets("full,fast") == ["full", "fast"]


def test_in_process_thread_limit(capsys):
    import numba
    too_many = numba.config.NUMBA_NUM_THREADS + 1
    assert cli.main([*TINY, "--in-process", "--threads", str(too_many)]) == 2
    assert "NUMBA_NUM_THREADS" in capsys.readouterr().err


def test_rounds_alternate_the_thread_counts_and_pool_the_frames(tmp_path, monkeypatch, capsys):
    order = []
    real = cli._run_task

    def recording(args, spec, threads):
        order.append(threads)
        return real(args, spec, threads)

    monkeypatch.setattr(cli, "_run_task", recording)
    paths = {"json": tmp_path / "r.json", "trace": tmp_path / "r.trace.json"}
    argv = [*TINY, "--threads", "1,2", "--in-process", "--rounds", "3", "--json", str(paths["json"]),
            "--trace", str(paths["trace"])]
    assert cli.main(argv) == 0
    assert order == [1, 2, 2, 1, 1, 2]
    doc = json.loads(paths["json"].read_text())
    assert doc["settings"]["rounds"] == 3
    assert [r["threads"] for r in doc["runs"]] == [1, 2]
    for r in doc["runs"]:
        assert r["rounds"] == 3 and r["frames"] == 6 and len(r["frame_ms"]) == 6 and len(r["per_frame"]) == 6
        assert len(r["round_frame_medians"]) == 3
        assert r["summary"]["frame"]["median"] == pytest.approx(float(np.median(r["frame_ms"])))
        # the same flight in every round
        assert [f["world"]["tick"] for f in r["per_frame"]] == [f["world"]["tick"] for f in r["per_frame"][:2]] * 3
    from bench.report import main_tables
    assert "fastest..slowest round" in main_tables(doc)
    # the rounds' frames follow one another on the trace's timeline
    trace = json.loads(paths["trace"].read_text())["traceEvents"]
    frames = sorted((e["ts"], e["dur"]) for e in trace if e.get("name") == "frame" and e["pid"] == trace[0]["pid"])
    assert len(frames) == 6
    assert all(a[0] + a[1] <= b[0] for a, b in zip(frames, frames[1:]))


def _run(threads, frame, kernel, python, preset="full", size=(64, 36)):
    def summary(v):
        return {"median": v, "p95": v}
    return {"preset": preset, "width": size[0], "height": size[1], "threads": threads,
            "summary": {"frame": summary(frame), "kernel": summary(kernel), "python": summary(python)}}


def test_reference_kernels_do_the_work_they_describe():
    """bench.reference's throughput-bound kernel computes its four integer chains (checked against
    the same steps in Python, modulo 2^64), the latency-bound one its converging chain."""
    from bench import reference as R
    mask = (1 << 64) - 1
    k = 0x9E3779B97F4A7C15

    def chains(seed, rounds):
        a, b, c, d = seed, seed ^ k, (seed + k) & mask, (seed * 3) & mask
        for j in range(rounds):
            a = ((a + j) & mask) ^ (a >> 7)
            b = ((b ^ j) + ((b << 3) & mask)) & mask
            c = ((c + k) & mask) ^ (c >> 11)
            d = ((d * 3) & mask) ^ j
        return a ^ b ^ c ^ d

    seeds = np.array([1, 2, 2**63 + 5], np.uint64)
    out = np.empty(3, np.uint64)
    R._throughput_only(seeds, 37, out)
    assert [int(v) for v in out] == [chains(int(s), 37) for s in seeds]
    start, res = np.array([0.0, 0.5]), np.empty(2)
    R._compute_only(start, 3, res)
    expect = []
    for x in start:
        for _ in range(3):
            x = x * 0.999 + 0.001
        expect.append(x)
    assert res.tolist() == expect
    assert R.time_throughput_reference() > 0 and R.time_compute_reference() > 0


def test_thread_scaling_by_hand():
    from bench.scaling import amdahl_ceiling, thread_scaling
    assert amdahl_ceiling(0.0, 2) == 2.0 and amdahl_ceiling(1.0, 2) == 1.0
    assert amdahl_ceiling(0.2, 2) == pytest.approx(1 / 0.6)
    runs = [_run(1, 10.0, 8.0, 2.0), _run(2, 6.0, 4.0, 2.0),
            _run(2, 5.0, 3.0, 2.0, size=(32, 18)),              # no 1-thread run at this size
            _run(1, 4.0, 3.0, 1.0, preset="fast"), _run(4, 2.0, 1.0, 1.0, preset="fast")]
    full, fast = thread_scaling(runs)
    assert (full["width"], full["threads"]) == (64, 2)
    assert full["frame_speedup"] == pytest.approx(10 / 6) and full["kernel_speedup"] == pytest.approx(2.0)
    assert full["python_speedup"] == pytest.approx(1.0) and full["python_share_1t"] == pytest.approx(0.2)
    assert full["ceiling"] == pytest.approx(1 / (0.2 + 0.8 / 2))
    assert fast["preset"] == "fast" and fast["threads"] == 4
    assert fast["ceiling"] == pytest.approx(1 / (0.25 + 0.75 / 4))
    assert thread_scaling([_run(1, 10.0, 8.0, 2.0)]) == []
    assert full["compute_speedup"] is None and full["convert_speedup"] is None   # (runs saved without them)
    assert full["throughput_speedup"] is None
    for run, ms, tms in zip(runs[:2], (0.5, 0.3), (0.8, 0.5)):
        run["summary"]["compute_alone"] = {"median": ms, "p95": ms}
        run["summary"]["throughput_alone"] = {"median": tms, "p95": tms}
    again = thread_scaling(runs)[0]
    assert again["compute_speedup"] == pytest.approx(0.5 / 0.3)
    assert again["throughput_speedup"] == pytest.approx(0.8 / 0.5)
    assert full["kernels"] == [] and fast["kernels"] == []     # (no kernel figures in these runs)


def test_kernel_losses_name_the_kernels_furthest_from_a_perfect_split():
    from bench.report import kernel_loss_table
    from bench.scaling import kernel_losses, thread_scaling

    def with_kernels(run, kernels):
        run["summary"]["kernels"] = {k: {"ms": {"median": ms}, "calls": {"median": calls}}
                                     for k, (ms, calls) in kernels.items()}
        return run
    one = with_kernels(_run(1, 10.0, 8.0, 2.0), {"a.setup": (4.0, 2), "a.raster": (2.0, 9), "a.blur": (2.0, 3),
                                                 "a.gone": (0.5, 1)})
    two = with_kernels(_run(2, 7.0, 5.0, 2.0), {"a.setup": (3.0, 2), "a.raster": (2.2, 9), "a.blur": (0.9, 3),
                                                "a.new": (0.3, 4)})
    rows = kernel_losses(one, two)
    assert [r["kernel"] for r in rows] == ["a.raster", "a.setup", "a.new", "a.blur", "a.gone"]
    raster = rows[0]
    assert raster["lost_ms"] == pytest.approx(1.2) and raster["speedup"] == pytest.approx(2.0 / 2.2)
    assert raster["calls"] == 9 and raster["ms_1t"] == 2.0 and raster["ms"] == 2.2
    assert rows[3]["lost_ms"] == pytest.approx(-0.1)                  # better than a perfect split
    assert rows[4]["ms"] == 0.0 and rows[4]["lost_ms"] == pytest.approx(-0.25)
    assert [r["kernel"] for r in kernel_losses(one, two, top=2)] == ["a.raster", "a.setup"]
    (entry,) = thread_scaling([one, two])
    assert entry["kernels"] == rows
    lines = kernel_loss_table([entry])
    assert lines[1].startswith("64x36, 2 threads: the kernels furthest from a perfect split")
    assert lines[3].split() == ["a.raster", "9", "2.000", "2.200", "0.91x", "1.200"]
    assert len(lines) == 3 + len(rows)


def test_summarize_and_fit():
    s = summarize(range(1, 101))
    assert s["median"] == 50.5 and s["p95"] == pytest.approx(95.05) and s["min"] == 1 and s["max"] == 100
    assert summarize([])["median"] is None
    f = fit_line([1, 2, 3], [5, 7, 9])
    assert f["slope"] == pytest.approx(2.0) and f["intercept"] == pytest.approx(3.0) and f["r2"] == pytest.approx(1.0)


def test_pass_profiler_attributes_work_to_passes_and_programs():
    prof = PassProfiler()
    prof.begin_frame()
    with prof.section("frame"):
        with prof.section("shadow"):
            prof.count("triangles_submitted", 10)
            with prof.section("raster"):
                prof.count("fragments_passed", 7)
        with prof.section("main"):
            prof.count("triangles_submitted", 5)
            with prof.section("raster"):
                pass
            with prof.section("gather"):
                pass
            with prof.section("fragment"), prof.section("fragment:sky"):
                pass
            prof.count("pixels_shaded", 100)
            with prof.section("raster"):
                pass
            with prof.section("fragment"), prof.section("fragment:glow"):
                pass
            prof.count("pixels_shaded", 3)
    frame = prof.end_frame()
    assert frame["pass_counters"]["shadow"] == {"triangles_submitted": 10, "fragments_passed": 7}
    assert frame["pass_counters"]["main"] == {"triangles_submitted": 5, "fragments_passed": 0, "pixels_shaded": 103}
    assert frame["shaded"] == {"main": {"sky/deferred": 100, "glow/forward": 3}}
    assert frame["batches"] == {"main": 1}
    assert set(frame["sections"]) >= {"frame", "shadow", "main", "raster", "fragment:sky"}


def test_traffic_model_by_hand():
    """10x10 screen, 4x4 shadow map, known counters; every term worked out by hand."""
    frame = {"pass_counters": {"shadow": {"fragments_passed": 5}, "main": {"fragments_passed": 120},
                               "hologram": {"fragments_passed": 4}},
             "shaded": {"main": {"surface/deferred": 30, "sprite/deferred": 70, "sprite/forward": 6},
                        "hologram": {"hologram/forward": 4}},
             "batches": {"main": 1}, "flash": 0.5}
    options = {"shadows": True, "shadow_size": 4, "bloom": True, "bloom_levels": 1, "bloom_iterations": 3,
               "fxaa": "quality", "hologram": True, "cache_static": False}
    outputs = {"surface": 2, "sprite": 2, "hologram": 2}
    got = frame_bytes(10, 10, options, frame, outputs)
    shadow = 16 * 4 + 5 * 8
    main = (2 * 100 * 16 + 100 * 4 + 120 * 8 + (3 * 100 * 4 + 120 * 4)
            + 30 * 32 + 30 * 9 * 4 + 70 * 32 + 6 * 64)
    hologram = 100 * 4 + 4 * 8 + 4 * 64
    bloom = (100 + 25) * 16 + 6 * 2 * 25 * 16          # one halving to 5x5, 6 blur passes
    composite = 100 * 20 + 100 * 20 + 25 * 16 + 2 * 5 * 10 * 16 + 100 * 16 + 100 * 3
    assert got["passes"] == {"shadow": shadow, "main": main, "hologram": hologram, "bloom": bloom,
                             "composite": composite}
    assert got["total"] == shadow + main + hologram + bloom + composite
    # FXAA's history (cache_static): the last luma read (4) and the kept plans (5) per pixel
    kept = frame_bytes(10, 10, {**options, "cache_static": True}, frame, outputs)
    assert kept["passes"]["composite"] == composite + 100 * 4 + 100 * 5


def test_kernel_timer_restores_the_dispatcher():
    from softgfx import jit
    from softgfx.post import to_rgb8
    from bench.kernel_timer import KernelTimer
    original = jit.Kernel.__call__
    img = np.zeros((3, 4, 4), np.float32)
    with KernelTimer() as timer:
        assert jit.Kernel.__call__ is not original
        to_rgb8(img)
    assert jit.Kernel.__call__ is original and timer.available
    assert [name for name, _, _ in timer.events] == ["composite._composite_kernel"]
    name, t0, t1 = timer.events[0]
    assert t1 >= t0


# ------------------------------------------------------------------------ subprocesses and JIT

def test_subprocess_per_thread_count(tmp_path):
    """The default path: a worker subprocess with NUMBA_NUM_THREADS=1 (python -m bench)."""
    out = tmp_path / "sub.json"
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.run([sys.executable, "-m", "bench", *TINY, "--threads", "1", "--preset", "fast",
                           "--json", str(out)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    doc = json.loads(out.read_text())
    run, = doc["runs"]
    assert run["numba"]["threads"] == 1 and run["numba"]["max_threads"] == 1
    assert run["preset"] == "fast" and run["options"]["bloom_levels"] == 1 and run["options"]["fxaa"] == "quality"
    assert "[fast]" in proc.stdout and "one subprocess per thread count" in proc.stdout


def test_warm_start_subprocess(full_run):
    from bench.jit_timing import start_time
    warm = start_time(96, 54, 1, cold=False)
    for key in ("import_s", "build_renderer_s", "first_frame_s", "total_s", "process_wall_s",
                "kernels_uncompiled_at_start", "kernels_registered"):
        assert key in warm, key
    assert warm["numba"]["threads"] == 1
    assert warm["kernels_registered"] > 10


@pytest.mark.slow
def test_cold_compile_subprocess():
    """A cold start compiles with an empty cache: every registered kernel lacks a cache entry."""
    from bench.jit_timing import jit_timings
    jit = jit_timings(96, 54, 1)
    assert jit["cold"]["kernels_uncompiled_at_start"] == jit["cold"]["kernels_registered"]
    assert jit["warm"]["kernels_uncompiled_at_start"] < jit["cold"]["kernels_uncompiled_at_start"]
    assert isinstance(jit["warm"]["primed"], bool)   # True when this test runs before any other filled the cache
    assert jit["cold"]["numba"]["cache_dir"] != jit["warm"]["numba"]["cache_dir"]
    assert jit["cold_helper"]["kernels_uncompiled_at_start"] == jit["cold_helper"]["kernels_registered"]
    assert jit["cold_helper"]["numba"]["cache_dir"] not in (jit["cold"]["numba"]["cache_dir"],
                                                          jit["warm"]["numba"]["cache_dir"])
    from bench.report import jit_table
    assert "cold compile time" in jit_table(jit) and "with the compile helper" in jit_table(jit)


def test_jit_table_columns():
    from bench.report import jit_table

    def start(total, uncompiled, helper=False):
        return {"import_s": 0.5, "build_renderer_s": 1.0, "first_frame_s": total - 1.5, "total_s": total,
                "process_wall_s": total + 0.3, "kernels_uncompiled_at_start": uncompiled, "compile_helper": helper}
    jit = {"cold": start(100.0, 52), "warm": start(1.5, 0), "compile_s": 98.5, "width": 806, "height": 453,
           "threads": 2, "preset": "full"}
    old = jit_table(jit).splitlines()
    assert "cold cache" in old[1] and "warm cache" in old[1] and "helper" not in old[1]
    jit.update(cold_helper=start(60.0, 52, helper=True), compile_helper_s=58.5)
    new = jit_table(jit).splitlines()
    assert new[1].split() == ["cold", "cache", "cold", "+", "helper", "warm", "cache"]
    first = next(line for line in new if line.startswith("first frame"))
    assert first.split()[-3:] == ["98.50", "58.50", "0.00"]
    assert any("with the compile helper" in line and "58.5 s" in line and "no helper" not in line for line in new)
    jit["cold_helper"]["compile_helper"] = False
    assert "no helper started" in jit_table(jit)


def test_nocache_preset_renders_the_full_picture_without_keeping_anything():
    from bench.flight import preset_options
    from game.render.frame import GameRenderer
    from game.flight import first_busy_tick
    from game.figures import _world_at
    from game.sim.tick_input import TickInput
    assert preset_options("nocache") == {"cache_static": False}
    world = _world_at(first_busy_tick())
    full = GameRenderer(96, 54, seed=7)
    bare = GameRenderer(96, 54, seed=7, **preset_options("nocache"))
    for _ in range(3):
        assert np.array_equal(full.render(world), bare.render(world))
    # the same world again: nothing is damaged, nothing drawn
    assert full.fb.history.damage.damaged_blocks == 0 and bare.fb.history is None
    for _ in range(3):
        world.step(TickInput(right=True, fire=True))
        assert np.array_equal(full.render(world), bare.render(world))
        assert full.fb.history.damage.damaged_blocks > 0
    assert full.pipe.stats.pixels_cached > 0 and bare.pipe.stats.pixels_cached == 0


def test_a_first_run_compiles_before_frames_are_timed(monkeypatch, capsys):
    """compile_first: no helper (a warm cache), nothing is done; with one, the opening frames are
    rendered (this process's share of the compile) and the helper is waited for, killed if it
    does not end."""
    import subprocess

    import game.kernel_signatures as ks
    from bench import worker
    config = {"preset": "full", "width": 64, "height": 36}
    monkeypatch.setattr(ks, "start_compile_helper", lambda: None)
    assert worker.compile_first(config, None) is False

    class FakeHelper:
        def __init__(self, hangs):
            self.calls, self.hangs = [], hangs

        def wait(self, timeout=None):
            self.calls.append(("wait", timeout))
            if self.hangs and timeout is not None:
                raise subprocess.TimeoutExpired("helper", timeout)

        def kill(self):
            self.calls.append(("kill",))

    for hangs, expected in ((False, [("wait", worker.HELPER_WAIT_S)]),
                            (True, [("wait", worker.HELPER_WAIT_S), ("kill",), ("wait", None)])):
        helper = FakeHelper(hangs)
        monkeypatch.setattr(ks, "start_compile_helper", lambda: helper)
        assert worker.compile_first(config, None, progress=True) is True
        assert helper.calls == expected
    assert "first run: compiling the kernels" in capsys.readouterr().err
