"""The paper's dribble metric over a set of head-to-head episodes, and its tables.

M = A's dribbles / (A's dribbles + B's dribbles): only *decisive* episodes (one side dribbled
the ball over its attacked end line) count; falls, a robot leaving the area, the ball over a
side line and time-outs count for neither and are reported beside M. The 95 % confidence
interval of M is Wilson's score interval over the decisive episodes (:func:`wilson_interval`),
which stays inside [0, 1] and behaves at M near 0 or 1, unlike the normal approximation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

from league.episodes import EpisodeResult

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
    return max(0.0, centre - half), min(1.0, centre + half)


def _mean(values: Sequence[float]) -> float | None:
    return sum(values) / len(values) if values else None


@dataclass(frozen=True)
class SideStats:
    """One policy's figures in a match."""

    policy: str
    dribbles: int
    mean_dribble_steps: float | None  # mean duration of its successful dribbles, policy steps
    mean_dribble_seconds: float | None
    falls: int
    outs: int  # left the area


@dataclass(frozen=True)
class MatchStats:
    """A against B over a set of episodes."""

    a: SideStats
    b: SideStats
    episodes: int
    m: float | None  # A's share of the decisive episodes
    ci_low: float | None
    ci_high: float | None
    time_outs: int
    ball_outs: int  # the ball over a side line
    falls: int  # episodes that ended with a fall (either robot or both)
    outs: int  # episodes that ended with a robot out of the area
    blue_dribbles: int  # dribbles by whichever policy played blue: the side bias
    red_dribbles: int

    @property
    def decisive(self) -> int:
        return self.a.dribbles + self.b.dribbles

    @classmethod
    def from_results(cls, a: str, b: str, results: Sequence[EpisodeResult]) -> MatchStats:
        """The figures of ``results`` (episodes of A = ``a`` against B = ``b``)."""
        sides = []
        for role, name in (("a", a), ("b", b)):
            won = [r for r in results if r.winner == role]
            sides.append(SideStats(
                name, len(won), _mean([r.steps for r in won]), _mean([r.seconds for r in won]),
                sum(r.fell(role) for r in results), sum(r.went_out(role) for r in results)))
        decisive = sides[0].dribbles + sides[1].dribbles
        ci = wilson_interval(sides[0].dribbles, decisive)
        ends = [r.end for r in results]
        return cls(sides[0], sides[1], len(results),
                   sides[0].dribbles / decisive if decisive else None,
                   ci[0] if ci else None, ci[1] if ci else None,
                   ends.count("time_limit"), ends.count("ball_out"), ends.count("fall"),
                   ends.count("out"),
                   sum(r.winner_side == "blue" for r in results),
                   sum(r.winner_side == "red" for r in results))

    def to_dict(self) -> dict:
        """Plain data for JSON, with the derived figures."""
        data = asdict(self)
        n = max(self.episodes, 1)
        data.update(decisive=self.decisive, time_out_rate=self.time_outs / n,
                    fall_rate=self.falls / n)
        return data


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f}%"


def _num(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def format_grid(rows: Sequence[Sequence[str]]) -> str:
    """Rows of cells as aligned columns, a rule under the first (the header)."""
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()
             for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def side_labels(a: str, b: str) -> tuple[str, str]:
    """How A and B are named in the tables: their policies, marked "(A)" and "(B)" when a
    policy plays itself."""
    return (f"{a} (A)", f"{b} (B)") if a == b else (a, b)


def format_match(stats: MatchStats) -> str:
    """The match as a table like the paper's Table 5, one row per policy, and its totals."""
    rows = [["policy", "dribble success M", "95% CI", "dribbles", "mean duration (steps)",
             "(s)", "falls", "outs"]]
    labels = side_labels(stats.a.policy, stats.b.policy)
    for label, side, m, ci in (
            (labels[0], stats.a, stats.m, (stats.ci_low, stats.ci_high)),
            (labels[1], stats.b, None if stats.m is None else 1 - stats.m,
             (None if stats.ci_high is None else 1 - stats.ci_high,
              None if stats.ci_low is None else 1 - stats.ci_low))):
        interval = "-" if ci[0] is None else f"[{_pct(ci[0])}, {_pct(ci[1])}]"
        rows.append([label, _pct(m), interval, str(side.dribbles),
                     _num(side.mean_dribble_steps), _num(side.mean_dribble_seconds, 2),
                     str(side.falls), str(side.outs)])
    n = stats.episodes
    footer = (f"{n} episodes: {stats.decisive} decisive, {stats.time_outs} time-outs "
              f"({_pct(stats.time_outs / n if n else None)}), {stats.falls} ended by a fall, "
              f"{stats.outs} by a robot out of the area, {stats.ball_outs} by the ball over a "
              f"side line; dribbles as blue {stats.blue_dribbles}, as red {stats.red_dribbles}")
    return format_grid(rows) + "\n" + footer


def format_crosstable(policies: Sequence[str], pairs: dict[tuple[str, str], MatchStats]) -> str:
    """M of each row policy against each column policy (``pairs`` keyed by (a, b))."""
    rows = [["M (row vs column)", *policies, "overall"]]
    for row in policies:
        cells, won, decisive = [], 0, 0
        for col in policies:
            if row == col:
                cells.append("")
                continue
            stats = pairs.get((row, col))
            flipped = stats is None
            stats = stats if stats is not None else pairs[(col, row)]
            mine = stats.b.dribbles if flipped else stats.a.dribbles
            won, decisive = won + mine, decisive + stats.decisive
            cells.append(_pct(mine / stats.decisive if stats.decisive else None))
        rows.append([row, *cells, _pct(won / decisive if decisive else None)])
    return format_grid(rows)
