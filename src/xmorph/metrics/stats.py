"""Statistics over independent runs (seeds)."""

from __future__ import annotations

import math

import numpy as np


def mean_ci(values) -> tuple[float, float]:
    """(mean, half-width of the 95 % Student-t interval); half-width NaN for fewer than two values."""
    from scipy import stats

    v = np.asarray([x for x in values if x is not None and not math.isnan(x)], dtype=float)
    if len(v) == 0:
        return math.nan, math.nan
    if len(v) == 1:
        return float(v[0]), math.nan
    return float(v.mean()), float(stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))
