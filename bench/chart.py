"""Charts (`--chart FILE.png`): stacked bars of the passes per configuration, and the sweep's curves.

matplotlib (the 'bench' extra of pyproject.toml) is imported only here, only when a chart is asked
for, with the non-interactive Agg backend.
"""
from __future__ import annotations

from .profiler import PASSES

SEGMENTS = (*PASSES, "outside passes")
COLORS = {"shadow": "#4c72b0", "prepare": "#da8bc3", "main": "#dd8452", "hologram": "#55a868", "bloom": "#c44e52",
          "composite": "#8172b3", "outside passes": "#937860", "frame": "#222222", "python": "#999999"}


def _pyplot():
    try:
        import matplotlib
    except ImportError as e:
        raise RuntimeError("--chart needs matplotlib: pip install -e '.[bench]'") from e
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _median(run, seg):
    s = run["summary"]
    return s["outside_passes"]["median"] if seg == "outside passes" else s["passes"][seg]["median"]


def pass_chart(runs: list[dict], path, title: str = "softgfx benchmark: median ms per pass") -> None:
    """Stacked bars, one per configuration, one segment per pass (medians), p95 frame as a tick."""
    plt = _pyplot()
    labels = [f"{r['width']}x{r['height']}\n{r['threads']}t {r['preset']}" for r in runs]
    fig, ax = plt.subplots(figsize=(max(7.0, 1.3 * len(runs) + 4.0), 5.0), dpi=100)
    bottoms = [0.0] * len(runs)
    xs = list(range(len(runs)))
    for seg in SEGMENTS:
        vals = [max(0.0, _median(r, seg) or 0.0) for r in runs]
        ax.bar(xs, vals, bottom=bottoms, color=COLORS[seg], label=seg, width=0.6)
        bottoms = [b + v for b, v in zip(bottoms, vals)]
    # The frame's p95 as a tick; one far above the bars (a stall) is drawn at the top, labelled,
    # so that it does not squash the bars.
    top = 1.6 * max(bottoms + [1e-3])
    p95 = [r["summary"]["frame"]["p95"] or 0.0 for r in runs]
    ax.scatter(xs, [min(v, top) for v in p95], marker="_", s=400, color=COLORS["frame"], label="frame p95",
               zorder=3)
    for x, v in zip(xs, p95):
        if v > top:
            ax.annotate(f"p95 {v:.0f} ms", (x, top), xytext=(0, -12), textcoords="offset points",
                        ha="center", fontsize=7)
    ax.set_ylim(0, top * 1.05)
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_ylabel("ms per frame (median)")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, format="png")
    plt.close(fig)


def sweep_chart(sweep: dict, path) -> None:
    """Two panels: ms against megapixels, ms against thousands of triangles submitted."""
    plt = _pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12.0, 4.8), dpi=100)
    pts = sweep["pixels"]
    if pts:
        x = [p["pixels"] / 1e6 for p in pts]
        a1.plot(x, [p["frame_ms"] for p in pts], "o-", color=COLORS["frame"], label="frame")
        for q in PASSES:
            a1.plot(x, [p["passes_ms"][q] for p in pts], ".-", color=COLORS[q], label=q)
    a1.set_xlabel("megapixels")
    a1.set_ylabel("median ms")
    a1.set_title("cost against pixel count")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=8)
    for kind, marker, label in (("subdivision", "o", "subdivisions"), ("asteroids", "s", "asteroid count")):
        pts = sweep[kind]
        if not pts:
            continue
        x = [p["triangles_submitted"] / 1e3 for p in pts]
        a2.plot(x, [p["frame_ms"] for p in pts], marker + "-", color=COLORS["frame"], label=f"frame ({label})")
        for q in ("shadow", "main"):
            a2.plot(x, [p["passes_ms"][q] for p in pts], marker + "--", color=COLORS[q], label=f"{q} ({label})")
    tw, th = sweep["triangle_size"]
    a2.set_xlabel("thousand triangles submitted per frame")
    a2.set_ylabel("median ms")
    a2.set_title(f"cost against triangle count ({tw}x{th})")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format="png")
    plt.close(fig)
