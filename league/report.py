"""The league page (``soccer-marl league report``): a registry as plain HTML and PNG figures.

``index.html`` holds the members table as ``soccer-marl league table`` prints it (ranked by the
conservative rating, with the Nash weights and scores), the figures ``league.plots`` draws
(``ratings.png``, ``payoff.png``, ``nash.png``) and the latest matches, newest first. A match
imported from a tournament (key ``tournament:<hash>:<index>``, ``league.tournament_import``)
whose episode is in the episode database given links to ``/replay/<episode id>``, which
``soccer-marl league serve`` (:mod:`league.serve`) answers with the episode in the browser
viewer. Every string from the registry is escaped; the page has no script.
"""

from __future__ import annotations

import html
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: The page's file; the figures lie beside it.
INDEX = "index.html"
#: How many of the latest matches the page lists.
MATCH_LIMIT = 200

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.5em; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; }
th { background: #eee; } tr:nth-child(even) td { background: #f8f8f8; }
.figures { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; } figcaption { font-size: 0.8em; max-width: 32em; }
img { max-width: 100%; max-height: 380px; border: 1px solid #ddd; }
.note { color: #555; font-size: 0.9em; }
"""


@dataclass(frozen=True)
class League:
    """What the page shows of a registry, read in one consistent view."""

    path: Path
    members: list[Any]  # league.registry.Member
    matches: list[Any]  # league.registry.Match, in id order
    ratings: dict[str, Any]  # league.ratings.Rating per member
    records: dict[str, Any]  # league.registry.Record per member
    rating_config: Any  # league.ratings.RatingConfig
    suites: dict[str, Any]
    payoff: Any  # league.payoff.PayoffTable
    nash: Any  # league.nash.NashAveraging, None without members


@dataclass(frozen=True)
class Report:
    """A written page: its folder, the names of its files (the page first) and the episode
    ids of the episode database, by match key (for the replay links)."""

    out: Path
    files: tuple[str, ...]
    episodes: Mapping[str, int]

    @property
    def index(self) -> Path:
        """The page itself."""
        return self.out / INDEX


class _Html(str):
    """Markup built here from escaped parts: put into the page as it is."""


def read_league(registry: str | Path, config: Any) -> League:
    """The registry's members, matches, ratings, payoff table (``config.payoff``, a
    ``league.config.LeagueConfig``) and Nash averaging."""
    from league.nash import empirical_win_probs, nash_averaging
    from league.payoff import PayoffTable
    from league.registry import Registry

    with Registry(registry, create=False) as reg:
        members, matches, ratings = reg.snapshot()
        records, rating_config, suites = reg.records(), reg.rating_config, reg.suites()
    payoff = PayoffTable(config.payoff)
    payoff.add_matches(matches)
    names = [m.name for m in members]
    nash = nash_averaging(names, empirical_win_probs(names, matches)) if names else None
    return League(Path(registry), members, matches, ratings, records, rating_config, suites,
                  payoff, nash)


def tournament_episodes(db: str | Path) -> dict[str, int]:
    """Every episode of the episode database ``db``: its match key as a tournament import
    stores it (``tournament:<hash>:<index>``) and its episode id."""
    from league.db import EpisodeDB, check_database_path
    from league.tournament_import import episode_key, tournament_key

    out = {}
    with EpisodeDB(check_database_path(db, must_exist=True)) as episodes:
        for t in episodes.tournaments():
            key = tournament_key(t)
            ids, results = episodes.episode_ids(t["id"]), episodes.episodes(t["id"])
            out.update({episode_key(key, r.spec.index): episode
                        for episode, r in zip(ids, results, strict=True)})
    return out


def draw_figures(league: League, out: Path) -> list[str]:
    """The ratings, payoff and (with Nash averaging) Nash figures into ``out``; their names
    (none without members)."""
    from league.plots import plot_nash, plot_payoff, plot_ratings

    if not league.members:
        return []
    plot_ratings(league.members, league.ratings, out / "ratings.png", league.rating_config.z)
    plot_payoff(league.members, league.payoff, out / "payoff.png")
    names = ["ratings.png", "payoff.png"]
    if league.nash is not None:
        plot_nash(league.nash, out / "nash.png")
        names.append("nash.png")
    return names


def write_report(registry: str | Path, config: Any, out: str | Path, db: str | Path | None = None,
                 limit: int = MATCH_LIMIT) -> Report:
    """Write the league page of ``registry`` into the folder ``out``: ``index.html`` and its
    figures; with ``db`` (an episode database) its tournament matches link to their replays.
    ``limit``: the latest matches listed."""
    from soccer_marl.files import write_text_atomic

    league = read_league(registry, config)
    episodes = {} if db is None else tournament_episodes(db)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures = draw_figures(league, out)
    write_text_atomic(out / INDEX, page(league, figures, episodes, limit))
    return Report(out, (INDEX, *figures), episodes)


# -- the page ---------------------------------------------------------------------------------
def page(league: League, figures: Sequence[str], episodes: Mapping[str, int],
         limit: int = MATCH_LIMIT) -> str:
    """The page's HTML: the members, the ``figures`` (file names beside it) and the latest
    ``limit`` matches, those in ``episodes`` (match key -> episode id) linked to replays."""
    title = f"The league of {league.path.name}"
    parts = [f"<h1>{_e(title)}</h1>", f'<p class="note">{_e(summary(league))}</p>',
             "<h2>Members</h2>", members_table(league),
             *(f'<p class="note">{_e(line)}</p>' for line in exploitability_lines(league)),
             "<h2>Figures</h2>", figures_html(figures, league.rating_config.z),
             "<h2>Matches</h2>", matches_html(league.matches, episodes, limit)]
    body = "\n".join(parts)
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f"<title>{_e(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n{body}\n"
            f"</body>\n</html>\n")


def summary(league: League) -> str:
    """One line: the registry, its size, the rating model and when the page was written."""
    c = league.rating_config
    draws = "left out" if c.draws == "exclude" else "as ties"
    return (f"{league.path}: {len(league.members)} members, {len(league.matches)} matches; "
            f"ratings: openskill {c.model}, draws {draws}; written "
            f"{time.strftime('%Y-%m-%d %H:%M')}")


def members_table(league: League) -> str:
    """The members table of ``soccer-marl league table`` as HTML."""
    from league.table import table_rows

    if not league.members:
        return '<p class="note">No members yet.</p>'
    rows = table_rows(league.members, league.ratings, league.records, league.rating_config.z,
                      league.nash, league.suites)
    return html_table("members", rows[0], rows[1:])


def exploitability_lines(league: League) -> list[str]:
    """Each main agent's exploitability estimate, as ``league table`` prints it."""
    from league.nash import empirical_win_probs, exploitability

    names = [m.name for m in league.members]
    return [f"Exploitability of main agent {e.main}: {e.win_rate:.1%}, the best exploiter's win "
            f"rate against it over their decisive matches ({e.exploiter})."
            for e in exploitability(league.members, empirical_win_probs(names, league.matches))]


_CAPTIONS = {
    "ratings": "Each learned member's rating mu against its training steps, with the band "
               "mu +- {z:g} sigma (a line per lineage); permanent members as dashed lines.",
    "payoff": "The payoff table: the row member's probability of beating the column member "
              "(exponentially weighted, draws left out), with the games counted; grey: none.",
    "nash": "Each member's weight in the maximum-entropy Nash mixture, its Nash score (the "
            "expected margin against the mixture) beside the bar.",
}


def figures_html(figures: Sequence[str], z: float) -> str:
    """The figures, each with its caption and linked to itself at full size; the image's id is
    its name without ``.png``."""
    if not figures:
        return '<p class="note">No figures: no members yet.</p>'
    items = []
    for name in figures:
        stem = name.rsplit(".", 1)[0]
        caption = _CAPTIONS[stem].format(z=z)
        items.append(f'<figure><a href="{_e(name)}"><img id="{_e(stem)}" src="{_e(name)}" '
                     f'alt="{_e(caption)}"></a><figcaption>{_e(caption)}</figcaption></figure>')
    return f'<div class="figures">\n{chr(10).join(items)}\n</div>'


def matches_html(matches: Sequence[Any], episodes: Mapping[str, int],
                 limit: int = MATCH_LIMIT) -> str:
    """The latest ``limit`` matches, newest first; a match whose episode is in ``episodes``
    links to ``/replay/<episode id>``."""
    if not matches:
        return '<p class="note">No matches yet.</p>'
    latest = list(reversed(matches))[:limit]
    note = (f"The latest {len(latest)} of {len(matches)} matches, newest first"
            + ("; a tournament episode's link plays it again in the browser viewer (under "
               "soccer-marl league serve)." if episodes else "."))
    header = ["match", "A", "B", "winner", "end", "steps", "seconds", "source", "replay"]
    rows = [[str(m.id), m.a, m.b, m.winner or "draw", m.end_kind.replace("_", " "),
             str(m.steps), f"{m.seconds:.1f}", m.source, _replay_link(episodes.get(m.key))]
            for m in latest]
    return f'<p class="note">{_e(note)}</p>\n{html_table("matches", header, rows)}'


def _replay_link(episode: int | None) -> str:
    if episode is None:
        return "-"
    return _Html(f'<a href="/replay/{int(episode)}">episode {int(episode)}</a>')


def html_table(table_id: str, header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A table: every cell escaped, but for markup built here."""
    def cells(tag: str, row: Sequence[str]) -> str:
        return "".join(f"<{tag}>{_e(cell)}</{tag}>" for cell in row)

    body = "\n".join(f"<tr>{cells('td', row)}</tr>" for row in rows)
    return (f'<table id="{_e(table_id)}">\n<thead><tr>{cells("th", header)}</tr></thead>\n'
            f"<tbody>\n{body}\n</tbody>\n</table>")


def _e(text: str) -> str:
    """``text`` escaped for HTML (quotes too), unless it is markup built here."""
    return text if isinstance(text, _Html) else html.escape(str(text), quote=True)
