"""Proportions of episodes and their confidence intervals."""

from __future__ import annotations

import math
from collections.abc import Sequence

#: The two-sided 95 % quantile of the standard normal distribution.
Z_95 = 1.959963984540054


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float] | None:
    """Wilson's score interval for a binomial proportion; None without trials."""
    if not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return None
    p, z2 = successes / trials, z * z
    denominator = 1.0 + z2 / trials
    centre = (p + z2 / (2 * trials)) / denominator
    half = z / denominator * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials * trials))
    # at p = 0 (p = 1) the lower (upper) bound is exactly 0 (1), not a rounding error off it
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


def mean_interval(values: Sequence[float], z: float = Z_95) -> tuple[float, float] | None:
    """The normal-approximation interval of the mean of ``values`` (their sample standard
    deviation over the root of their number); None with fewer than two values."""
    n = len(values)
    if n < 2:
        return None
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    half = z * sd / math.sqrt(n)
    return mean - half, mean + half


def share(count: int, total: int) -> float | None:
    """``count / total``; None without a total."""
    return count / total if total else None
