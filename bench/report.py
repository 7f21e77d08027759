"""The printed tables: one per preset (configurations as columns), the JIT, the sweep, the comparison."""
from __future__ import annotations

from game.settings import PRESET_DESCRIPTIONS

from .compare import run_key
from .profiler import PASSES

PASS_LABELS = {
    "shadow": "shadow (depth map from the light)",
    "prepare": "prepare (vertex + setup, damage)",
    "main": "main (opaque + blended, MRT)",
    "hologram": "hologram (transparent)",
    "bloom": "bloom (blur passes)",
    "composite": "composite (FXAA + 8-bit, fused)",
}
STAGE_ORDER = ("vertex", "setup", "binning", "raster", "gather", "fragment", "merge")
LABEL_WIDTH = 40
CELL_WIDTH = 18


def _ms(v) -> str:
    return "-" if v is None else (f"{v:.2f}" if abs(v) < 10 else f"{v:.1f}")


def _mp(summary: dict, flag: bool = False) -> str:
    cell = f"{_ms(summary['median'])} / {_ms(summary['p95'])}"
    return cell + (" !" if flag else "")


def _count(v) -> str:
    return "-" if v is None else f"{v:,.0f}"


def _threads(t) -> str:
    return f"{t} thread" + ("" if t == 1 else "s")


def _table(header: list[str], rows: list[tuple]) -> list[str]:
    """rows: (label, [cells]) or (section title,) for a heading line."""
    lines = ["".ljust(LABEL_WIDTH) + "".join(h.rjust(CELL_WIDTH) for h in header)]
    for row in rows:
        if len(row) == 1:
            lines.append(row[0])
        else:
            label, cells = row
            lines.append(label.ljust(LABEL_WIDTH)[:LABEL_WIDTH] + "".join(c.rjust(CELL_WIDTH) for c in cells))
    return lines


def preset_table(runs: list[dict], flagged: set | None = None) -> list[str]:
    """The table of one preset's runs (columns: size x threads)."""
    flagged = flagged or set()
    header = [f"{r['width']}x{r['height']} {r['threads']}t" for r in runs]
    S = [r["summary"] for r in runs]
    W = [r["work"] for r in runs]
    keys = [run_key(r) for r in runs]
    rows: list[tuple] = [("time per frame, ms: median / p95",)]
    for p in PASSES:
        rows.append((f"  {PASS_LABELS[p]}", [_mp(s["passes"][p], (k, p) in flagged) for s, k in zip(S, keys)]))
        if p == "composite":
            rows.append(("    FXAA luma pre-pass (kernels)", [_mp(s["composite_split"]["luma"]) for s in S]))
            rows.append(("    FXAA+bloom+vignette+8-bit (kernel)", [_mp(s["composite_split"]["fused"]) for s in S]))
    rows.append(("  outside passes (scene setup)", [_mp(s["outside_passes"], (k, "outside passes") in flagged)
                                                   for s, k in zip(S, keys)]))
    rows.append(("  frame", [_mp(s["frame"], (k, "frame") in flagged) for s, k in zip(S, keys)]))
    rows.append(("  fps (at the median frame)", [f"{s['fps']['at_median']:.1f}" if s["fps"]["at_median"] else "-"
                                                for s in S]))
    rows.append(("where the frame's time goes, ms: median / p95",))
    rows.append(("  inside numba kernels", [_mp(s["kernel"]) for s in S]))
    rows.append(("  Python-side (outside kernels)", [_mp(s["python"]) for s in S]))
    rows.append(("    inside pipeline stages (numpy glue)", [_mp(s["python_split"]["in_stages"]) for s in S]))
    rows.append(("    between stages (draw calls, clears)", [_mp(s["python_split"]["between_stages"]) for s in S]))
    for p in (*PASSES, "outside passes"):
        rows.append((f"    in {p}", [_mp(s["python_by_pass"][p]) for s in S]))
    rows.append(("  8-bit conversion alone (reference)", [_mp(s["convert_alone"]) for s in S]))
    rows.append(("  latency-bound kernel (reference)",
                 [_mp(s["compute_alone"]) if s.get("compute_alone") else "-" for s in S]))
    rows.append(("  throughput-bound kernel (reference)",
                 [_mp(s["throughput_alone"]) if s.get("throughput_alone") else "-" for s in S]))
    rows.append(("pipeline stages, all passes, ms: median / p95 (and the median outside kernels)",))
    stage_names = sorted({n for s in S for n in s["stages"]},
                         key=lambda n: (STAGE_ORDER.index(n.split(":")[0]) if n.split(":")[0] in STAGE_ORDER
                                        else len(STAGE_ORDER), n))
    for n in stage_names:
        label = f"    {n}" if ":" in n else f"  {n}"
        rows.append((label, [_mp(s["stages"][n]) if n in s["stages"] else "-" for s in S]))
        if n in S[0].get("python_by_stage", {}):
            rows.append((f"    {n}: outside kernels", [_ms(s["python_by_stage"][n]["median"])
                                                       if n in s.get("python_by_stage", {}) else "-" for s in S]))
    rows.append(("work per frame (median)",))
    rows.append(("  draws", [_count(w["draws"]) for w in W]))
    rows.append(("  kernel calls (from Python)", [_count(w.get("kernel_calls")) for w in W]))
    for p in (*PASSES, "outside passes"):
        rows.append((f"    in {p}", [_count(w.get("kernel_calls_by_pass", {}).get(p)) for w in W]))
    rows.append(("  triangles submitted", [_count(w["triangles_submitted"]) for w in W]))
    rows.append(("  triangles culled (back faces)", [_count(w["triangles_culled"]) for w in W]))
    rows.append(("  triangles clipped", [_count(w["triangles_clipped"]) for w in W]))
    rows.append(("  triangles rasterized", [_count(w["triangles_rasterized"]) for w in W]))
    rows.append(("  pixels shaded (fragment invocations)", [_count(w["pixels_shaded"]) for w in W]))
    rows.append(("  pixels from the shade cache", [_count(w.get("pixels_cached", 0)) for w in W]))
    rows.append(("  screen blocks redrawn (damage)", [f"{w.get('damaged', 1.0) * 100:.0f}%" for w in W]))
    rows.append(("  FXAA blocks decided again", [f"{w.get('fxaa_replanned', 1.0) * 100:.0f}%" for w in W]))
    rows.append(("  output blocks composited again", [f"{w.get('composited', 1.0) * 100:.0f}%" for w in W]))
    rows.append(("  overdraw (depth-passed frags / pixel)", [f"{w['overdraw']:.2f}" for w in W]))
    rows.append(("  shaded fragments / screen pixel", [f"{w['shading_rate']:.2f}" for w in W]))
    rows.append(("  render-target bytes touched, MB", [f"{w['bytes_touched'] / 1e6:.1f}" for w in W]))
    for p in PASSES:
        rows.append((f"    {p}", [f"{w['bytes_by_pass'].get(p, 0) / 1e6:.1f}" for w in W]))
    rows.append(("machine during the run",))
    rows.append(("  other processes' CPU share", [_share(r["cpu_load"]) for r in runs]))
    rows.append(("  numba threads / layer", [f"{r['numba']['threads']} / {r['numba']['threading_layer']}"
                                            if r.get("numba") else "-" for r in runs]))
    if any(r.get("rounds", 1) > 1 for r in runs):
        rows.append(("  median frame, fastest..slowest round", [_round_range(r.get("round_frame_medians", []))
                                                                 for r in runs]))
    return _table(header, rows)


def _times(v) -> str:
    return "-" if v is None else f"{v:.2f}x"


def scaling_table(entries: list[dict]) -> list[str]:
    """One column per multi-thread run: its speed-ups against 1 thread and their ceiling."""
    if not entries:
        return []
    header = [f"{e['width']}x{e['height']} {e['threads']}t" for e in entries]
    rows = [("thread scaling against the 1-thread run (medians)",),
            ("  frame speed-up", [_times(e["frame_speedup"]) for e in entries]),
            ("  inside numba kernels", [_times(e["kernel_speedup"]) for e in entries]),
            ("  Python-side (one thread at any count)", [_times(e["python_speedup"]) for e in entries]),
            ("  Python-side share of the 1t frame", ["-" if e["python_share_1t"] is None
                                                     else f"{100 * e['python_share_1t']:.0f}%" for e in entries]),
            ("  ceiling with that share (Amdahl)", [_times(e["ceiling"]) for e in entries]),
            ("  8-bit conversion alone (reference)", [_times(e.get("convert_speedup")) for e in entries]),
            ("  latency-bound kernel (the cores)", [_times(e.get("compute_speedup")) for e in entries]),
            ("  throughput-bound kernel (ceiling)", [_times(e.get("throughput_speedup")) for e in entries])]
    return ["", *_table(header, rows), *kernel_loss_table(entries)]


def kernel_loss_table(entries: list[dict]) -> list[str]:
    """Per multi-thread run: the kernels furthest above a perfect split of their 1-thread time."""
    out = []
    for e in entries:
        rows = e.get("kernels") or []
        if not rows:
            continue
        t = e["threads"]
        out += ["", f"{e['width']}x{e['height']}, {t} threads: the kernels furthest from a perfect split of their "
                    f"1-thread time (medians, ms a frame)",
                f"  {'kernel':44s} {'calls':>6s} {'1t':>7s} {f'{t}t':>7s} {'speed-up':>9s} {f'lost (= {t}t - 1t/{t})':>22s}"]
        for r in rows:
            calls = "-" if r["calls"] is None else f"{r['calls']:.0f}"
            out.append(f"  {r['kernel']:44s} {calls:>6s} {r['ms_1t']:7.3f} {r['ms']:7.3f} {_times(r['speedup']):>9s} "
                       f"{r['lost_ms']:22.3f}")
    return out


def _round_range(medians: list) -> str:
    return "-" if not medians else f"{min(medians):.1f}..{max(medians):.1f}"


def _share(load: dict) -> str:
    v = (load or {}).get("others_share")
    return "-" if v is None else f"{100 * v:.0f}%"


LEGEND = """\
Notes: p95 is numpy's linearly interpolated 95th percentile of the measured frames. 'outside
passes' = frame - sum of the passes (model matrices, asteroid meshes rebuilt on respawn).
'Python-side' = frame - time inside numba entry kernels (each call timed, dispatch included):
the interpreter, numpy and allocation between kernels, split into the part inside the pipeline's
stage sections (numpy glue around the stage kernels) and the part between them (draw-call
validation, uniform packing, matrices, target clears). The composite's conversion to 8-bit is
fused into the FXAA kernel; '8-bit conversion alone' times composite_to_rgb8 on its own after
the frame, for reference (not part of the frame), and the 'latency-bound' and 'throughput-bound'
kernels register arithmetic alone (bench/reference.py), equal items split between the threads.
The latency-bound one (a dependent chain) runs t times as fast on t free cores, or on t hardware
threads of one core: its speed-up is what the cores gave during the run (a virtual machine's
neighbours can take part of the second). The throughput-bound one (independent chains that keep
a core's integer units busy) runs t times as fast only on t cores of their own; hardware threads
sharing one core (SMT) share its units and gain much less. Its speed-up is the ceiling for
kernels that are, like the renderer's, limited by what a core issues: when it is well below the
latency-bound one, the threads are hardware threads of one core. 'Kernel calls': the entry kernels a
frame calls from Python (each a dispatch and, for a parallel one, a wake-up of numba's threads),
median a frame, in all and by pass. Overdraw = fragments passing
the depth test in the main and hologram passes per screen pixel (1.00 = each pixel written
once); the opaque batch is shaded once per visible pixel through a visibility buffer, so
shaded/pixel can be lower.
Bytes: the model in bench/traffic.py (each target byte once per kernel sweep; the bloom's is an
upper bound). 'Pixels from the shade cache': visible pixels of repeated opaque draws that were
copied or resolved from kept values instead of shaded (the sky is not drawn at all with the full
preset: it is the background the frame starts from). 'Screen blocks redrawn': the share of 8x8
blocks the frame's damage (softgfx.damage) let the passes draw: the others can only hold what they
held, and keep it. 'FXAA blocks decided again': the share of 8x8 blocks whose FXAA decisions were
made again; the others kept theirs, since the luma around them did not change
(softgfx.post.fxaa_history); 'output blocks composited again': those whose 8-bit output could
change (all three are 100% with the nocache preset). 'prepare' is the vertex and setup stages of
the main and hologram passes' draws, run before those passes so that the frame's damage is known
first; the passes then rasterize, shade and merge. 'other processes' CPU share': CPU time of
everything else on the machine / (cores x wall time) during the run; above a few percent the
times are inflated (a virtual machine's neighbours do not show there: compare the rounds). With
--rounds N every configuration is measured N times, the thread counts in turn, and the figures
pool the frames of all rounds. 'Thread scaling': each multi-thread run against the 1-thread run
of the same size; the ceiling is the best speed-up any run could reach while the Python side takes
the share of the frame it takes at 1 thread (it runs on one thread whatever the count;
bench/scaling.py); below it, the kernels whose time is furthest above a perfect split of their
1-thread time ('lost'; medians of each kernel's time a frame, so they need not add up to the
kernels' total). A '!' marks a figure slower than the --compare run."""


def main_tables(result: dict, flagged: set | None = None) -> str:
    out = []
    s, m = result["settings"], result["machine"]
    out.append(f"softgfx benchmark: flight seed {s['flight']['seed']}, ticks {s['flight']['measured_tick']}.. "
               f"({s['flight']['ticks_per_frame']} per frame), {s['frames']} frames after {s['warmup']} warm-up"
               + (f", in each of {s['rounds']} rounds" if s.get("rounds", 1) > 1 else ""))
    out.append(f"CPU: {m['cpu_model']} ({m['usable_cores']} usable cores); Python {m['python']}, numpy {m['numpy']}, "
               f"numba {m['numba']} (threading layer {m['numba_threading_layer']}); thread counts set with "
               f"{s['thread_control']}")
    for preset in s["presets"]:
        runs = [r for r in result["runs"] if r["preset"] == preset]
        if not runs:
            continue
        out.append("")
        out.append(f"[{preset}] {PRESET_DESCRIPTIONS.get(preset, '')}")
        out.extend(preset_table(runs, flagged))
        out.extend(scaling_table([e for e in result.get("scaling") or () if e["preset"] == preset]))
    out.append("")
    out.append(LEGEND)
    return "\n".join(out)


def window_table(win: dict) -> str:
    """The --window run: the game's own loop, window and display on the flight's replay."""
    def mp(name):
        return _mp(win[name]) if win.get(name) else "-"
    fps = win.get("fps")
    lines = [f"the game in a window, default settings, {win['ticks']} ticks of the flight "
             f"({win['ticks'] / 60:.1f} s at 60 Hz): `{' '.join(win['command'])}`"]
    rows = [
        ("frames shown", f"{win['frames']:,}"),
        ("fps (frames / seconds shown)", "-" if fps is None else f"{fps:.1f}"),
        ("ticks with a frame of their own", f"{win['ticks_shown']:,} of {win['ticks']:,}"),
        ("render, ms: median / p95", mp("render_ms")),
        ("present, ms: median / p95", mp("present_ms")),
        ("  of it beside the next render, median", _ms(win.get("overlap_ms"))),
        ("loop's work per frame, ms: median / p95", mp("work_ms")),
        ("frames over the 16.7 ms tick", f"{win['over_budget_frames']:,}"),
        ("ticks missed after a frame over budget", f"{win['missed_ticks_over_budget']:,}"),
        ("ticks missed while not running", f"{win['missed_ticks_elsewhere']:,}"),
    ]
    for label, value in rows:
        lines.append(label.ljust(LABEL_WIDTH) + value.rjust(CELL_WIDTH + 4))
    return "\n".join(lines)


def jit_table(jit: dict) -> str:
    c, w = jit["cold"], jit["warm"]
    columns = [("cold cache", c)]
    h = jit.get("cold_helper")
    if h is not None:
        columns.append(("cold + helper", h))
    columns.append(("warm cache", w))
    rows = [
        ("import (numpy, numba, softgfx, game)", "import_s"),
        ("build the GameRenderer (assets)", "build_renderer_s"),
        ("first frame", "first_frame_s"),
        ("total (import + build + first frame)", "total_s"),
        ("subprocess wall time", "process_wall_s"),
    ]
    lines = [f"JIT start-up at {jit['width']}x{jit['height']}, {_threads(jit['threads'])}, {jit['preset']} "
             f"(fresh subprocesses), seconds",
             "".ljust(LABEL_WIDTH) + "".join(name.rjust(CELL_WIDTH) for name, _ in columns)]
    for label, key in rows:
        lines.append(label.ljust(LABEL_WIDTH) + "".join(f"{col[key]:.2f}".rjust(CELL_WIDTH) for _, col in columns))
    lines.append("kernels without a cache entry at start".ljust(LABEL_WIDTH)
                 + "".join(str(col["kernels_uncompiled_at_start"]).rjust(CELL_WIDTH) for _, col in columns))
    lines.append(f"cold compile time (cold - warm first frame): {jit['compile_s']:.1f} s")
    if h is not None:
        started = "" if h.get("compile_helper") else " (no helper started: one core, or SOFTGFX_COMPILE_HELPER=0)"
        lines.append(f"  with the compile helper (a second process compiling the game's kernel list, as the game's "
                     f"first start does): {jit['compile_helper_s']:.1f} s{started}")
    if w.get("primed"):
        lines.append("(the normal cache was empty: a first start filled it, the warm column is the second)")
    return "\n".join(lines)


def _fit_text(fit, unit: str) -> str:
    if not fit or fit.get("slope") is None:
        return "-"
    return f"{fit['intercept']:.1f} ms + {fit['slope']:.2f} ms per {unit} (r2 {fit['r2']:.2f})"


def sweep_table(sweep: dict) -> str:
    cols = ("frame", *PASSES, "python")
    head = "".ljust(24) + "".join(c[:9].rjust(10) for c in cols)
    lines = [f"Sweep ({sweep['preset']}, {sweep['frames']} frames after {sweep['warmup']} warm-up per point, "
             f"{_threads(sweep.get('threads'))}): median ms"]

    def row(label, p):
        vals = [p["frame_ms"], *(p["passes_ms"][q] for q in PASSES), p["python_ms"]]
        return label.ljust(24) + "".join(_ms(v).rjust(10) for v in vals)

    lines.append("by pixel count")
    lines.append(head)
    for p in sweep["pixels"]:
        lines.append(row(f"  {p['width']}x{p['height']} {p['pixels'] / 1e6:.2f}MP", p))
    fits = sweep["fits"]
    if fits.get("ms_per_mpixel"):
        lines.append(f"  fit: frame = {_fit_text(fits['ms_per_mpixel']['frame'], 'Mpixel')}")
    tw, th = sweep["triangle_size"]
    for kind, title, unit_key in (("subdivision", "asteroid subdivisions", "ms_per_ktriangle_subdivision"),
                                  ("asteroids", "asteroid count", "ms_per_ktriangle_asteroids")):
        if not sweep[kind]:
            continue
        lines.append(f"by {title} at {tw}x{th}")
        lines.append(head)
        for p in sweep[kind]:
            what = f"s={p['subdivisions']}" if kind == "subdivision" else f"{p['asteroids']} ast"
            lines.append(row(f"  {what} {p['triangles_submitted'] / 1e3:.0f}k tris", p))
        if fits.get(unit_key):
            lines.append(f"  fit: frame = {_fit_text(fits[unit_key]['frame'], '1000 triangles submitted')}")
    lines.append("  (tris = triangles submitted per frame, all passes; s = icosphere subdivisions of the "
                 "asteroid mesh, 20 x 4^s triangles each)")
    return "\n".join(lines)


def compare_table(cmp: dict, old_path: str) -> str:
    lines = [f"Compared with {old_path} (slower = ratio > {1 + cmp['threshold']:.2f}): median ms old -> new"]
    for r in cmp["rows"]:
        flag = "  SLOWER" if r["slower"] else ""
        lines.append(f"  {r['config']:<28} {r['metric']:<16} {_ms(r['old_ms']):>8} -> {_ms(r['new_ms']):>8}  "
                     f"x{r['ratio']:.2f}{flag}")
    if cmp["unmatched_new"]:
        lines.append(f"  not in the old run: {', '.join(cmp['unmatched_new'])}")
    if cmp["unmatched_old"]:
        lines.append(f"  only in the old run: {', '.join(cmp['unmatched_old'])}")
    n = len(cmp["slower"])
    lines.append(f"  {n} figure{'s' if n != 1 else ''} slower by more than {100 * cmp['threshold']:.0f}%")
    return "\n".join(lines)
