"""The statistics of a quantity over the runs of a study, shared by study/aggregate.py,
scripts/paper_table.py and scripts/paper_ensemble.py: the mean, the standard deviation and
the Student-t intervals (of the mean; of one more run, the prediction interval).
"""
import math
from typing import NamedTuple

import numpy as np
from scipy import stats


class Interval(NamedTuple):
    n: int
    mean: float
    sd: float     # sample standard deviation (N - 1); nan for one value
    half: float   # half-width of the mean's interval: t s / sqrt(N)
    one: float    # half-width of one run's prediction interval: t s sqrt(1 + 1/N)
    min: float
    max: float


def mean_interval(values, level=0.95):
    """The Interval of the finite numbers among `values` (None and nan left out), or None
    when there are none. With one value, sd and the half-widths are nan."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    n = len(x)
    if n == 0:
        return None
    mean = float(np.mean(x))
    if n < 2:
        return Interval(n, mean, math.nan, math.nan, math.nan, float(x[0]), float(x[0]))
    sd = float(np.std(x, ddof=1))
    t = float(stats.t.ppf((1 + level) / 2, n - 1))
    return Interval(n, mean, sd, t * sd / math.sqrt(n), t * sd * math.sqrt(1 + 1 / n),
                    float(np.min(x)), float(np.max(x)))
