"""Tournament results into the league registry: every stored episode becomes a match.

Each tournament policy spec is mapped to a member: one given in ``names`` (spec -> member), else
the member of that name, else the one member with that policy spec, else (a policy file) the
one member whose file has the same sha256; with ``add_missing`` a spec no member fits is added
under its own name. An episode's key is ``tournament:<id>:<index>``, the id a hash of the
tournament's row (when it was made, its policies, seed and configuration), so the same
tournament imported again, from anywhere, adds nothing twice; a tournament that was still
running or was interrupted can be imported and imported again later for the rest.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from league.registry import Match, Member, Registry, RegistryError, file_sha256


@dataclass
class ImportSummary:
    """What an import did."""

    tournaments: list[int] = field(default_factory=list)
    added: int = 0  # new matches
    present: int = 0  # matches stored before
    members_added: list[str] = field(default_factory=list)
    #: tournaments of teams left out (the league rates 1v1 players)
    teams_skipped: list[int] = field(default_factory=list)


def team_size(tournament: Mapping[str, Any]) -> int:
    """The players per team of a stored tournament (its row's ``team_size``)."""
    return int(tournament["team_size"])


def tournament_key(tournament: Mapping[str, Any]) -> str:
    """A tournament's identity, from its episode-database row (not the file it lies in)."""
    ident = {k: tournament[k] for k in ("created", "kind", "policies", "seed",
                                        "episodes_per_pair", "config")}
    return hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]


def episode_key(tournament: str, index: int) -> str:
    """The match key of episode ``index`` of the tournament whose :func:`tournament_key` is
    ``tournament``."""
    return f"tournament:{tournament}:{index}"


def episode_match(result: Any, key: str, a: str, b: str, origin: str) -> Match:
    """The match of a tournament episode (``league.episodes.EpisodeResult``) between members
    ``a`` (the episode's A) and ``b``."""
    spec = result.spec
    return Match(key=key, a=a, b=b, outcome=result.winner or "draw", end_kind=result.end,
                 seed=spec.seed, a_side=spec.a_side, steps=result.steps,
                 seconds=result.seconds, source="tournament", origin=origin)


def resolve_member(spec: str, members: Sequence[Member]) -> Member | None:
    """The member a tournament's policy ``spec`` stands for (see the module docstring); None
    when none fits; RegistryError when several do."""
    tests = [lambda m: m.name == spec, lambda m: m.policy == spec]
    if Path(spec).is_file():
        sha = file_sha256(spec)
        tests.append(lambda m: m.sha256 == sha)
    for fits in tests:
        found = [m for m in members if fits(m)]
        if len(found) > 1:
            raise RegistryError(f"policy {spec!r} fits several members "
                                f"({', '.join(m.name for m in found)}); say which with --as "
                                f"{spec}=NAME")
        if found:
            return found[0]
    return None


def import_tournament(registry: Registry, episodes: Any,
                      tournament_ids: Sequence[int] | None = None, *,
                      names: Mapping[str, str] | None = None,
                      add_missing: bool = False) -> ImportSummary:
    """Record the episodes of ``tournament_ids`` (default: every tournament) of the episode
    database ``episodes`` (a ``league.db.EpisodeDB`` or its path, which must exist) as matches
    in ``registry``, with their ratings, in one transaction."""
    from league.db import EpisodeDB, check_database_path

    if isinstance(episodes, (str, os.PathLike)):
        with EpisodeDB(check_database_path(episodes, must_exist=True)) as db:
            return import_tournament(registry, db, tournament_ids, names=names,
                                     add_missing=add_missing)
    tournaments = {t["id"]: t for t in episodes.tournaments()}
    ids = sorted(tournaments) if tournament_ids is None else list(tournament_ids)
    unknown = [i for i in ids if i not in tournaments]
    if unknown:
        known = ", ".join(map(str, tournaments)) or "none"
        raise RegistryError(f"no tournament {unknown[0]} in {episodes.path} (tournaments: "
                            f"{known})")
    teams = [i for i in ids if team_size(tournaments[i]) > 1]
    if teams and tournament_ids is not None:
        raise RegistryError(f"tournament {teams[0]} of {episodes.path} is a match of teams "
                            f"(team size {team_size(tournaments[teams[0]])}); the league "
                            f"rates 1v1 players")
    ids = [i for i in ids if i not in teams]
    summary = ImportSummary(tournaments=ids, teams_skipped=teams)
    with registry.transaction():
        for tid in ids:
            tournament = tournaments[tid]
            member = _members(registry, tournament["policies"], names or {}, add_missing,
                              summary)
            key = tournament_key(tournament)
            matches = [episode_match(r, episode_key(key, r.spec.index), member[r.spec.a],
                                     member[r.spec.b], f"{episodes.path} tournament {tid}")
                       for r in episodes.episodes(tid)]
            added = registry.record_matches(matches)
            summary.added += added
            summary.present += len(matches) - added
    return summary


def _members(registry: Registry, specs: Sequence[str], names: Mapping[str, str],
             add_missing: bool, summary: ImportSummary) -> dict[str, str]:
    """Each spec's member name, adding the missing ones when asked."""
    out = {}
    for spec in specs:
        if spec in names:
            out[spec] = registry.member(names[spec]).name
            continue
        found = resolve_member(spec, registry.members())
        if found is None:
            if not add_missing:
                raise RegistryError(f"policy {spec!r} is no member of {registry.path}; add it "
                                    f"(soccer-marl league add NAME {spec}), map it with --as "
                                    f"{spec}=NAME, or pass --add-missing")
            found = registry.add_member(spec, spec)
            summary.members_added.append(spec)
        out[spec] = found.name
    return out
