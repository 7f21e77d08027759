"""Summaries of per-frame series: median, p95 (numpy's linear interpolation), mean, min, max."""
from __future__ import annotations

import numpy as np


def summarize(values) -> dict:
    """{'median', 'p95', 'mean', 'min', 'max', 'n'} of a sequence of numbers (all None if empty)."""
    a = np.asarray([v for v in values if v is not None], dtype=np.float64)
    if a.size == 0:
        return {"median": None, "p95": None, "mean": None, "min": None, "max": None, "n": 0}
    return {"median": float(np.median(a)), "p95": float(np.percentile(a, 95.0)), "mean": float(a.mean()),
            "min": float(a.min()), "max": float(a.max()), "n": int(a.size)}


def fit_line(x, y) -> dict:
    """Least-squares y = intercept + slope x: {'slope', 'intercept', 'r2'} (None with < 2 points)."""
    x = np.asarray(x, np.float64)
    y = np.asarray(y, np.float64)
    if x.size < 2 or np.ptp(x) == 0:
        return {"slope": None, "intercept": None, "r2": None}
    slope, intercept = np.polyfit(x, y, 1)
    resid = y - (intercept + slope * x)
    total = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float((resid ** 2).sum()) / total if total > 0 else 1.0
    return {"slope": float(slope), "intercept": float(intercept), "r2": r2}
