"""`--compare OLD.json`: this run's medians against a saved run's, per configuration and pass.

Configurations are matched on (preset, width, height, threads). For each pass, the time outside
the passes, and the whole frame, ratio = new median / old median; a ratio above 1 + threshold is
flagged as slower. Configurations or figures missing from either run are listed, not compared.
"""
from __future__ import annotations

import json

from .profiler import PASSES

METRICS = (*PASSES, "outside passes", "frame")


def run_key(run: dict) -> str:
    return f"{run['preset']}/{run['width']}x{run['height']}/{run.get('threads')}t"


def _median(run: dict, metric: str):
    s = run["summary"]
    if metric == "frame":
        return s["frame"]["median"]
    if metric == "outside passes":
        return s["outside_passes"]["median"]
    return s["passes"][metric]["median"]


def load_runs(path) -> list[dict]:
    """The runs of a saved --json file; ValueError if it is not one."""
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    if not isinstance(doc, dict) or not isinstance(doc.get("runs"), list):
        raise ValueError(f"{path}: not a benchmark JSON file (no 'runs' list)")
    return doc["runs"]


def compare_runs(new_runs: list[dict], old_runs: list[dict], threshold: float = 0.10) -> dict:
    """{'threshold', 'rows': [{'config', 'metric', 'old_ms', 'new_ms', 'ratio', 'slower'}], 'slower':
    [rows flagged], 'unmatched_new', 'unmatched_old'}."""
    old_by_key = {run_key(r): r for r in old_runs}
    new_keys = {run_key(r) for r in new_runs}
    rows = []
    for run in new_runs:
        key = run_key(run)
        old = old_by_key.get(key)
        if old is None:
            continue
        for metric in METRICS:
            try:
                o, n = _median(old, metric), _median(run, metric)
            except (KeyError, TypeError):
                continue
            if o is None or n is None:
                continue
            ratio = n / o if o > 0 else (1.0 if n == 0 else float("inf"))
            rows.append({"config": key, "metric": metric, "old_ms": o, "new_ms": n, "ratio": ratio,
                         "slower": bool(ratio > 1.0 + threshold)})
    return {"threshold": threshold, "rows": rows, "slower": [r for r in rows if r["slower"]],
            "unmatched_new": sorted(new_keys - set(old_by_key)),
            "unmatched_old": sorted(set(old_by_key) - new_keys)}
