"""The per-episode figures of a set of head-to-head episodes, the paper's dribble metric M, and
their tables.

The headline figures are shares of *all* episodes: each side's dribble rate (its dribbles over
the episodes played) with Wilson's 95 % interval, each side's falls and exits from the area, and
how the episodes ended (time-outs, falls, robots out, the ball over a side line).

M = A's dribbles / (A's dribbles + B's dribbles), the paper's figure (its Table 5), counts only
the *decisive* episodes (one side dribbled the ball over its attacked end line); the falls, a
robot leaving the area, the ball over a side line and the time-outs count for neither side, so
a policy that mostly falls can still score a high M. Its 95 % confidence interval is Wilson's
score interval over the decisive episodes (:func:`wilson_interval`), which stays inside [0, 1]
and behaves at M near 0 or 1, unlike the normal approximation.

In the game (``task="game"``) a win is a goal, and a goal ends the episode: each side's
dribbles are its goals, so its dribble rate is its goals per episode, and the figures add the
goal difference per episode (A's goals less B's over all episodes) with its 95 % interval
(:func:`~soccer_marl.intervals.mean_interval` over the episodes' differences of -1, 0 or 1).
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from league.episodes import EpisodeResult
from soccer_marl.console import counted
from soccer_marl.intervals import mean_interval, share, wilson_interval
from soccer_marl.tasks.falls import CAUSES

#: How wide the footers of the tables are wrapped.
WIDTH = 100


def _mean(values: Sequence[float]) -> float | None:
    return sum(values) / len(values) if values else None


@dataclass(frozen=True)
class SideStats:
    """One policy's figures in a match; its rates are shares of all ``episodes`` of the match."""

    policy: str
    dribbles: int
    mean_dribble_steps: float | None  # mean duration of its successful dribbles, policy steps
    mean_dribble_seconds: float | None
    falls: int  # episodes in which its robot fell
    outs: int  # episodes in which its robot left the area
    episodes: int  # episodes of the match, the denominator of the rates
    #: its falls by cause (``soccer_marl.tasks.falls.CAUSES``; "unrecorded" for episodes read
    #: back from the database, which keeps no causes)
    fall_causes: dict[str, int] = field(default_factory=dict)

    @property
    def dribble_rate(self) -> float | None:
        """Its dribbles over all episodes."""
        return share(self.dribbles, self.episodes)

    @property
    def dribble_rate_ci(self) -> tuple[float, float] | None:
        """Wilson's 95 % interval of :attr:`dribble_rate`."""
        return wilson_interval(self.dribbles, self.episodes)

    @property
    def dribble_rate_ci_low(self) -> float | None:
        ci = self.dribble_rate_ci
        return None if ci is None else ci[0]

    @property
    def dribble_rate_ci_high(self) -> float | None:
        ci = self.dribble_rate_ci
        return None if ci is None else ci[1]

    @property
    def fall_rate(self) -> float | None:
        """The share of all episodes in which its robot fell."""
        return share(self.falls, self.episodes)

    @property
    def out_rate(self) -> float | None:
        """The share of all episodes in which its robot left the area."""
        return share(self.outs, self.episodes)

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON, with the per-episode rates."""
        return {**asdict(self), "dribble_rate": self.dribble_rate,
                "dribble_rate_ci_low": self.dribble_rate_ci_low,
                "dribble_rate_ci_high": self.dribble_rate_ci_high,
                "fall_rate": self.fall_rate, "out_rate": self.out_rate}


def _fall_causes(results: Sequence[EpisodeResult], role: str) -> dict[str, int]:
    """The falls of ``role`` by cause, causes in :data:`~soccer_marl.tasks.falls.CAUSES`
    order, then "unrecorded"."""
    counts = dict.fromkeys(CAUSES, 0)
    for r in results:
        if r.fell(role):
            cause = r.fall_cause(role) or "unrecorded"
            counts[cause] = counts.get(cause, 0) + 1
    return counts


@dataclass(frozen=True)
class MatchStats:
    """A against B over a set of episodes."""

    a: SideStats
    b: SideStats
    episodes: int
    m: float | None  # the paper's M: A's share of the decisive episodes
    ci_low: float | None  # Wilson's 95 % interval of M, over the decisive episodes
    ci_high: float | None
    time_outs: int
    ball_outs: int  # the ball over a side line
    falls: int  # episodes that ended with a fall (either robot or both)
    outs: int  # episodes that ended with a robot out of the area
    blue_dribbles: int  # dribbles by whichever policy played blue: the side bias
    red_dribbles: int
    task: str = "dribble"  # or "game": the wins are goals

    @property
    def goal_difference(self) -> float | None:
        """A's goals less B's per episode (in the dribble, the dribbles')."""
        return share(self.a.dribbles - self.b.dribbles, self.episodes)

    @property
    def goal_difference_ci(self) -> tuple[float, float] | None:
        """The 95 % interval of :attr:`goal_difference` over the episodes' differences, clipped
        to the differences' range [-1, 1]."""
        rest = self.episodes - self.a.dribbles - self.b.dribbles
        ci = mean_interval([1.0] * self.a.dribbles + [-1.0] * self.b.dribbles + [0.0] * rest)
        return None if ci is None else (max(ci[0], -1.0), min(ci[1], 1.0))

    @property
    def decisive(self) -> int:
        return self.a.dribbles + self.b.dribbles

    @property
    def decisive_rate(self) -> float | None:
        """The share of all episodes that one side won by a dribble."""
        return share(self.decisive, self.episodes)

    @property
    def time_out_rate(self) -> float | None:
        return share(self.time_outs, self.episodes)

    @property
    def fall_rate(self) -> float | None:
        """The share of all episodes that ended with a fall (either robot or both)."""
        return share(self.falls, self.episodes)

    @property
    def out_rate(self) -> float | None:
        """The share of all episodes that ended with a robot out of the area."""
        return share(self.outs, self.episodes)

    @property
    def ball_out_rate(self) -> float | None:
        """The share of all episodes that ended with the ball over a side line."""
        return share(self.ball_outs, self.episodes)

    @classmethod
    def from_results(cls, a: str, b: str, results: Sequence[EpisodeResult],
                     task: str = "dribble") -> MatchStats:
        """The figures of ``results`` (episodes of ``task`` of A = ``a`` against B = ``b``)."""
        sides = []
        for role, name in (("a", a), ("b", b)):
            won = [r for r in results if r.winner == role]
            sides.append(SideStats(
                name, len(won), _mean([r.steps for r in won]), _mean([r.seconds for r in won]),
                sum(r.fell(role) for r in results), sum(r.went_out(role) for r in results),
                len(results), _fall_causes(results, role)))
        decisive = sides[0].dribbles + sides[1].dribbles
        ci = wilson_interval(sides[0].dribbles, decisive)
        ends = [r.end for r in results]
        return cls(sides[0], sides[1], len(results),
                   sides[0].dribbles / decisive if decisive else None,
                   ci[0] if ci else None, ci[1] if ci else None,
                   ends.count("time_limit"), ends.count("ball_out"), ends.count("fall"),
                   ends.count("out"),
                   sum(r.winner_side == "blue" for r in results),
                   sum(r.winner_side == "red" for r in results), task)

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON, with the derived figures: each side's per-episode rates (under
        ``a`` and ``b``), the shares of all episodes by how they ended, and the paper's M
        (``m``, ``ci_low``, ``ci_high``: decisive episodes only); in the game also the goals
        for and against A and the goal difference per episode with its interval."""
        data = asdict(self)
        data.update(a=self.a.to_dict(), b=self.b.to_dict(), decisive=self.decisive,
                    decisive_rate=self.decisive_rate, time_out_rate=self.time_out_rate,
                    fall_rate=self.fall_rate, out_rate=self.out_rate,
                    ball_out_rate=self.ball_out_rate)
        if self.task == "game":
            ci = self.goal_difference_ci
            data.update(goals_for=self.a.dribbles, goals_against=self.b.dribbles,
                        goal_difference=self.goal_difference,
                        goal_difference_ci_low=None if ci is None else ci[0],
                        goal_difference_ci_high=None if ci is None else ci[1])
        return data


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f}%"


def _num(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def format_interval(ci: tuple[float | None, float | None] | None) -> str:
    """``[low%, high%]``, or "-" without an interval."""
    if ci is None or ci[0] is None or ci[1] is None:
        return "-"
    return f"[{_pct(ci[0])}, {_pct(ci[1])}]"


def format_count(count: int, total: int) -> str:
    """``count (share%)`` of ``total``."""
    return f"{count} ({_pct(share(count, total))})"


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


#: The columns of :func:`format_match`.
MATCH_COLUMNS = ("policy", "dribbles (share of all) [95% CI]", "falls", "outs",
                 "mean dribble", "paper's M (decisive only)")


#: The columns of :func:`format_match` for the game: the wins are goals.
GAME_COLUMNS = ("policy", "goals (per episode) [95% CI]", "falls", "outs", "time to goal",
                "share of the goals")


def format_match(stats: MatchStats) -> str:
    """The match as a table, one row per policy: its dribbles as a share of all episodes with
    Wilson's 95 % interval, its falls and exits from the area (shares of all episodes), the mean
    duration of its dribbles (policy steps, simulated seconds) and the paper's M with its
    interval (its Table 5, decisive episodes only); then how the episodes ended. In the game
    the wins are goals, and the footer opens with the goal difference per episode."""
    game = stats.task == "game"
    rows = [list(GAME_COLUMNS if game else MATCH_COLUMNS)]
    labels = side_labels(stats.a.policy, stats.b.policy)
    n = stats.episodes
    for label, side, m, ci in (
            (labels[0], stats.a, stats.m, (stats.ci_low, stats.ci_high)),
            (labels[1], stats.b, None if stats.m is None else 1 - stats.m,
             (None if stats.ci_high is None else 1 - stats.ci_high,
              None if stats.ci_low is None else 1 - stats.ci_low))):
        duration = ("-" if side.mean_dribble_steps is None else
                    f"{_num(side.mean_dribble_steps)} ({_num(side.mean_dribble_seconds, 2)} s)")
        dribbles = f"{format_count(side.dribbles, n)} {format_interval(side.dribble_rate_ci)}"
        paper = "-" if m is None else f"{_pct(m)} {format_interval(ci)}"
        rows.append([label, dribbles, format_count(side.falls, n), format_count(side.outs, n),
                     duration, paper])
    if game:
        gd, ci = stats.goal_difference, stats.goal_difference_ci
        footer = (f"goal difference per episode, {labels[0]} less {labels[1]}: "
                  f"{_num(gd, 3)} [95% CI {_num(None if ci is None else ci[0], 3)}, "
                  f"{_num(None if ci is None else ci[1], 3)}]. {counted(n, 'game')}: "
                  f"{stats.decisive} with a goal ({_pct(stats.decisive_rate)}), "
                  f"{stats.time_outs} time-outs ({_pct(stats.time_out_rate)}), {stats.falls} "
                  f"ended by a fall ({_pct(stats.fall_rate)}), {stats.outs} by a robot off the "
                  f"field ({_pct(stats.out_rate)}), {stats.ball_outs} by the ball out "
                  f"({_pct(stats.ball_out_rate)}); goals as blue {stats.blue_dribbles}, as red "
                  f"{stats.red_dribbles}. Goals per episode with Wilson's 95% CI (a goal ends "
                  f"the game); time to goal in policy steps (seconds).")
    else:
        footer = (f"{counted(n, 'episode')}: {stats.decisive} decisive "
                  f"({_pct(stats.decisive_rate)}), {stats.time_outs} time-outs "
                  f"({_pct(stats.time_out_rate)}), {stats.falls} ended by a fall "
                  f"({_pct(stats.fall_rate)}), {stats.outs} by a robot out of the area "
                  f"({_pct(stats.out_rate)}), {stats.ball_outs} by the ball over a side line "
                  f"({_pct(stats.ball_out_rate)}); dribbles as blue {stats.blue_dribbles}, as "
                  f"red {stats.red_dribbles}. Shares of all episodes with Wilson's 95% CI; mean "
                  f"dribble in policy steps (seconds); the paper's M counts the decisive "
                  f"episodes only.")
    return format_grid(rows) + "\n" + textwrap.fill(footer, WIDTH)


def _crosstable_cells(policies: Sequence[str], pairs: dict[tuple[str, str], MatchStats],
                      per_episode: bool) -> list[list[str]]:
    """One row per policy: its share against each column policy and overall, of the decisive
    episodes (M) or of all episodes (``per_episode``: the dribble rate)."""
    rows = []
    for row in policies:
        cells, won, total = [], 0, 0
        for col in policies:
            if row == col:
                cells.append("")
                continue
            stats = pairs.get((row, col))
            flipped = stats is None
            stats = stats if stats is not None else pairs[(col, row)]
            mine = stats.b.dribbles if flipped else stats.a.dribbles
            of = stats.episodes if per_episode else stats.decisive
            won, total = won + mine, total + of
            cells.append(_pct(share(mine, of)))
        rows.append([row, *cells, _pct(share(won, total))])
    return rows


def format_crosstable(policies: Sequence[str], pairs: dict[tuple[str, str], MatchStats],
                      dribble_rate: bool = True) -> str:
    """The paper's M of each row policy against each column policy (``pairs`` keyed by
    (a, b)), decisive episodes only, and (``dribble_rate``) below it the row policy's dribbles
    as a share of all the episodes of each pair."""
    text = format_grid([["paper's M (row vs column), decisive only", *policies, "overall"],
                        *_crosstable_cells(policies, pairs, per_episode=False)])
    if dribble_rate:
        text += "\n\n" + format_grid([["dribble rate (row vs column), of all episodes",
                                       *policies, "overall"],
                                      *_crosstable_cells(policies, pairs, per_episode=True)])
    return text
