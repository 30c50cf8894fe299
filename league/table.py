"""The league table: each member's rank by conservative rating, its kind, role, steps, record,
rating, Nash weight and score, and its suite's worst opponent, as cells of text."""

from __future__ import annotations

from typing import Any

from league.suite_jobs import worst_opponent


def table_rows(members: Any, ratings: Any, records: Any, z: float, nash: Any = None,
               suites: Any = None) -> list[list[str]]:
    """The league table's cells, the header first: ``league table`` prints them
    (``league.league_cli.format_table``), the league page shows them (``league.report``)."""
    order = sorted(members, key=lambda m: (-ratings[m.name].conservative(z), m.id))
    rows = [["rank", "member", "kind", "role", "steps", "parent", "games", "W-D-L", "mu", "sigma",
             f"mu - {z:g} sigma"] + (["Nash weight", "Nash score"] if nash else [])
            + (["suite worst"] if suites else [])]
    for rank, m in enumerate(order, 1):
        r, rec = ratings[m.name], records[m.name]
        extra = [f"{nash.weight(m.name):.3f}", f"{nash.score(m.name):+.3f}"] if nash else []
        if suites:
            extra.append(suite_worst(suites.get(m.name)))
        role = "-" if m.role is None else m.role.replace("_", " ") + (" (live)" if m.learner
                                                                     else "")
        rows.append([str(rank), m.name, m.kind, role,
                     str(m.steps) if m.kind == "learned" else "-",
                     m.parent or "-", str(rec.games), f"{rec.wins}-{rec.draws}-{rec.losses}",
                     f"{r.mu:.2f}", f"{r.sigma:.2f}", f"{r.conservative(z):.2f}", *extra])
    return rows


def suite_worst(figures: Any) -> str:
    """A member's worst dribble rate on its suite and the opponent ("-": no suite played)."""
    if not figures:
        return "-"
    worst = worst_opponent(figures)
    return f"{figures[worst].dribble_rate:.0%} ({worst})"
