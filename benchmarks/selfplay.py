"""Issue #12's league figures: an hour-long league run, killed with SIGKILL mid-training and
resumed, then the latest member in tournaments against the first PPO member, the scripted
dribbler and every earlier member, and the ratings over the generations.

1. **Training** (skipped when the run folder holds a finished run, its run card ``run.yaml``):
   ``soccer-marl league train --config CONFIG --out RUN --league DB [--steps N]``, or, for a run
   folder an interruption left (its ``league.yaml`` there), ``soccer-marl league train --resume
   RUN [--steps N]`` (the registry and the rest come from the folder).
2. **The kill** (``--kill-after`` seconds into the training, 0: none; then at the first moment
   of the league stage when a league match of an iteration after the latest checkpoint is in
   the registry, :func:`kill_due`): the training runs in a process group of its own, which gets
   SIGKILL; then the registry must pass ``PRAGMA
   integrity_check``, every checkpoint must load (``read_checkpoint``), every policy file
   (``learner.pt``, the snapshots) must load and match its member's sha256, and no temporary
   file may lie where the resume does not remove it (the run folder and ``snapshots/``). The
   run is resumed to its end, and then: the registry passes again, every match stored before
   the kill is there exactly once with the same result, the match count has only grown, every
   checkpoint and policy file loads and no temporary file is left. The kill's record, with the
   matches before it, is kept in the run folder (``benchmark_kill.json``), so a later run of
   this script on the finished folder reports it too.
3. **Tournaments** (``league.tournament.run``, stored in the episode database and imported into
   the league registry, so that they rate the members too): the latest member against the first
   PPO member and against the scripted dribbler over ``--episodes`` each, and against every
   other earlier member over ``--earlier-episodes``; M (the latest member's share of the
   decisive episodes) with its 95 % Wilson interval. *The latest member* is the last snapshot
   of the run (``<learner>-g<N>``, the run card's last ``snapshot_members``), *the first PPO
   member* its first (``-g1``): snapshots are fixed policies with a rating of their own, while
   the learner member (``learner.pt``) keeps moving and its rating mixes its whole training.
4. **Ratings**: every snapshot's rating from the registry after the tournaments (mu, sigma,
   the conservative mu - 3 sigma) against its generation and training steps; they *rise* when
   the Spearman rank correlation of generation and mu is above 0 and the latest's mu is above
   the first's. The league figure (``league.plots``) goes with them.

Aims (issue #12): training wall-clock of at least 60 minutes (the run card's); M >= 60 % against
the first member and against the scripted dribbler; not beaten by any earlier member (M >= 50 %
against each: the earlier member does not win most of the decisive episodes); ratings rising;
every kill check passed. Booleans count as 1 (met) or 0.

The results go to ``runs/benchmarks/league.json`` (``--record``: the recorded
``benchmarks/results/league.json``, and the figure to ``docs/figures/league.png``; ``--json``
any path); the exit status is 1 when an aim is not met.

**A population** (``--population CONFIG``, issue 35: ``configs/league/population.yaml``, a
main agent and a main exploiter on one registry, ``league.population``):

1. ``soccer-marl league population CONFIG`` to its end (each learner resumes where its folder
   holds a checkpoint), SIGKILLed once (``--kill-after``; then when every learner has recorded
   league games, the exploiters running, and the main agent has a league game after its
   latest checkpoint, :func:`kill_due_population`) with the checks above over every learner's
   folder, and resumed. The kill's record is kept in the main agent's folder.
2. The final main agent (its last snapshot) against the shipped ``ppo-dribble`` and the
   scripted dribbler (``--episodes`` each), every earlier main generation and every exploiter
   snapshot and final self (``--earlier-episodes`` each), imported into the registry; then Nash
   averaging over the main generations' matches, their ratings against the generation, and
   the suite (``--suite-episodes`` per opponent, ``ppo-dribble`` beside it on the same seeds).
   Each result is kept in the main agent's folder (``benchmark_matches.json``) as it comes, so
   the script run again (a session ended) plays only what is missing.
3. ``--ship``: the final main agent as ``policies/shipped/league-dribble.pt`` with its card
   (the main agent's run card, the member's lineage, steps and figures); registering the name
   in ``policies.shipped.SHIPPED`` is a change to the code, made with the shipped file.

Aims (issue 35, :data:`POPULATION_AIMS`): at most 240 minutes of training (the longest
learner's run card); at least 10 main generations through the gate (snapshots not taken by
``every_steps``); Spearman of generation and mu at least 0.9; M >= 60 % against every earlier
main generation, every exploiter entrant and ``ppo-dribble``; the exploiters' best win rate
(1 - M) at most 40 %; the final main agent the largest weight of the Nash mixture; on the suite
no opponent where it dribbles less often than ``ppo-dribble`` and falls at most 10 % against
each; every kill check passed. ``--record`` writes ``benchmarks/results/selfplay.json`` and
``docs/figures/selfplay.png``.

Usage::

    python benchmarks/selfplay.py --record
    python benchmarks/selfplay.py --skip-training --episodes 100   # redo the tournaments
    python benchmarks/selfplay.py --population configs/league/population.yaml --record --ship
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from league.train_config import DEFAULT_TRAIN_CONFIG
from soccer_marl import files
from soccer_marl.bench import common

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "league.json"
FIGURE = REPO / "docs" / "figures" / "league.png"
DEFAULT_OUT = Path("runs") / "benchmarks" / "league.json"
DEFAULT_FIGURE = Path("runs") / "benchmarks" / "league.png"
DEFAULT_CONFIG = f"configs/{DEFAULT_TRAIN_CONFIG}"  # league train's own default
DEFAULT_RUN = Path("runs") / "league" / "gated"
DEFAULT_REGISTRY = Path("runs") / "league" / "gated.sqlite"
#: The kill's record in the run folder (with the matches stored before the kill).
KILL_RECORD = "benchmark_kill.json"
#: Seconds between looks at a training run that is to be killed.
POLL_S = 1.0
#: Seconds a training command may take (None: no limit).
TRAIN_TIMEOUT_S: float | None = None
#: Aims as (low, high) on the figures.
AIMS = {"wall_minutes": (60.0, None), "m_vs_first": (0.60, None), "m_vs_scripted": (0.60, None),
        "earlier_members_beating_latest": (None, 0), "ratings_rising": (1, None),
        "kill_checks_passed": (1, None)}
#: M below this against an earlier member: it beat the latest.
BEATEN_BELOW = 0.5


@dataclass(frozen=True)
class Entrant:
    """A tournament's policy: its member name, policy spec and, for a snapshot, its place."""

    name: str
    policy: str
    generation: int | None = None
    steps: int | None = None


# -- training and the kill ---------------------------------------------------------------------
def cli_command(args: Sequence[str]) -> list[str]:
    """``soccer-marl ARGS`` as this interpreter runs it."""
    return [sys.executable, "-m", "soccer_marl.cli", *args]


def shown(command: Sequence[str]) -> str:
    """A command as a person types it (``soccer-marl ...``)."""
    return " ".join(["soccer-marl", *command[3:]])


def train_command(run_dir: Path, config: str, db: Path, steps: int | None) -> list[str]:
    """The command that trains ``run_dir`` on: a fresh run, or ``--resume`` once the folder
    holds a run's ``league.yaml``."""
    from league.train_config import RUN_CONFIG

    budget = [] if steps is None else ["--steps", str(steps)]
    if (run_dir / RUN_CONFIG).is_file():
        return cli_command(["league", "train", "--resume", str(run_dir), *budget])
    return cli_command(["league", "train", "--config", config, "--out", str(run_dir), "--league",
                        str(db), *budget])


def finished(run_dir: Path) -> bool:
    """Whether ``run_dir`` holds a finished run (its run card)."""
    return (run_dir / "run.yaml").is_file()


def registry_of(run_dir: Path, default: Path) -> Path:
    """The registry the run in ``run_dir`` plays in (its ``league.yaml``), else ``default``."""
    from league.train_config import RUN_CONFIG

    path = run_dir / RUN_CONFIG
    if path.is_file():
        return Path(yaml.safe_load(path.read_text())["registry"])
    return default.resolve()


def run_training(command: list[str]) -> dict[str, Any]:
    """Run a training command to its end; SystemExit when it fails."""
    start = time.monotonic()
    print(f"\n{shown(command)}", flush=True)
    try:
        code = subprocess.run(command, timeout=TRAIN_TIMEOUT_S).returncode
    except subprocess.TimeoutExpired:
        raise SystemExit(f"{shown(command)} took over {TRAIN_TIMEOUT_S} s") from None
    if code != 0:
        raise SystemExit(f"{shown(command)} failed with exit status {code}")
    return {"command": shown(command), "seconds": round(time.monotonic() - start, 1),
            "killed": False}


def kill_due(run_dir: Path, registry: Path, elapsed: float, kill_after: float) -> bool:
    """Whether the training in ``run_dir`` is to be killed now: ``kill_after`` seconds in, and
    in the league stage, mid-way between checkpoints: the registry holds a snapshot member
    (``-g1``) and a league match of an iteration after the run's latest checkpoint, which the
    resume trains again without counting that match twice."""
    import sqlite3

    from league.registry import Registry, RegistryError
    from soccer_marl.training import checkpoints

    if elapsed < kill_after or not registry.is_file():
        return False
    found = checkpoints.checkpoints(run_dir)
    if not found:
        return False
    try:
        with Registry(registry, create=False) as r:
            iterations = [int(k.split(":")[-3]) for k in r.match_keys("league:")]
            snapshot = any(m.name.endswith("-g1") for m in r.members())
    except (OSError, RegistryError, sqlite3.Error):  # still being made
        return False
    return snapshot and bool(iterations) and max(iterations) > max(found)


def run_until_killed(command: list[str], run_dir: Path, registry: Path, kill_after: float,
                     due: Callable[[float], bool] | None = None) -> dict[str, Any]:
    """Run a training command in a process group of its own and send the whole group SIGKILL
    once :func:`kill_due` (or ``due`` of the seconds elapsed); what happened (``killed``
    False: it ended first)."""
    print(f"\n{shown(command)}  (SIGKILL after {kill_after:g} s)", flush=True)
    start = time.monotonic()
    process = subprocess.Popen(command, start_new_session=True)
    try:
        while process.poll() is None:
            elapsed = time.monotonic() - start
            if (due(elapsed) if due is not None
                    else kill_due(run_dir, registry, elapsed, kill_after)):
                with contextlib.suppress(ProcessLookupError):  # it ended at that moment
                    os.killpg(process.pid, signal.SIGKILL)
                process.wait()
                seconds = time.monotonic() - start
                print(f"\nsent SIGKILL to process group {process.pid} after {seconds:.0f} s",
                      flush=True)
                return {"command": shown(command), "seconds": round(seconds, 1), "killed": True,
                        "kill_after_s": kill_after, "signal": "SIGKILL",
                        "process_group": process.pid, "at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
            time.sleep(POLL_S)
    finally:
        if process.poll() is None:  # this script was interrupted: no training left behind
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    if process.returncode != 0:
        raise SystemExit(f"{shown(command)} failed with exit status {process.returncode}")
    return {"command": shown(command), "seconds": round(time.monotonic() - start, 1),
            "killed": False, "kill_after_s": kill_after,
            "note": "the run ended before the kill was due"}


def keys_digest(keys: Sequence[str]) -> str:
    """The sha256 of the sorted match keys (a short check that two lists agree)."""
    return hashlib.sha256("\n".join(sorted(keys)).encode()).hexdigest()


def check_files(run_dir: Path, registry: Any) -> dict[str, Any]:
    """Checkpoints that do not load, policy files (``learner.pt``, the snapshots) that do not
    load or differ from their member's sha256, and the temporary files of killed writes (those
    in the run folder and ``snapshots/`` the resume removes; any other is ``left``)."""
    from league.registry import file_sha256
    from league.trainer import LATEST, SNAPSHOTS
    from policies import load_policy
    from soccer_marl.training import checkpoints

    found = checkpoints.checkpoints(run_dir)
    bad_checkpoints = []
    for path in found.values():
        try:
            checkpoints.read_checkpoint(path)
        except ValueError as exc:
            bad_checkpoints.append(str(exc))
    members = {str(m.policy): m for m in registry.members()}
    files = [p for p in [run_dir / LATEST, *sorted((run_dir / SNAPSHOTS).glob("*.pt"))]
             if p.is_file()]
    bad_files = []
    for path in files:
        member = members.get(str(path.resolve()))
        try:
            load_policy(path, task="dribble")
        except (OSError, ValueError) as exc:
            bad_files.append(f"{path}: {' '.join(str(exc).split())[:200]}")
            continue
        if (member is not None and path.name != LATEST
                and member.sha256 != file_sha256(path)):
            bad_files.append(f"{path}: not the file of member {member.name} (sha256)")
    cleaned = {run_dir.resolve(), (run_dir / SNAPSHOTS).resolve()}
    temporary = sorted(run_dir.rglob(".*.tmp"))
    return {"checkpoints": len(found), "bad_checkpoints": bad_checkpoints,
            "policy_files": len(files), "bad_policy_files": bad_files,
            "temporary_files": [str(p) for p in temporary if p.parent.resolve() in cleaned],
            "temporary_files_left": [str(p) for p in temporary
                                     if p.parent.resolve() not in cleaned]}


def check_runs(run_dirs: Sequence[Path], registry: Any) -> dict[str, Any]:
    """:func:`check_files` over every run folder of the registry's learners, merged (counts
    added, lists joined)."""
    merged: dict[str, Any] = {}
    for run_dir in run_dirs:
        for key, value in check_files(run_dir, registry).items():
            merged[key] = merged.get(key, 0 if isinstance(value, int) else []) + value
    return merged


def check_killed(run_dir: Path | Sequence[Path],
                 registry_path: Path) -> tuple[dict[str, Any], list[dict]]:
    """The checks right after the kill (over the run folder, or each of a population's), and
    the matches stored then (as dicts)."""
    from league.registry import Registry

    run_dirs = [run_dir] if isinstance(run_dir, Path) else list(run_dir)
    if not registry_path.is_file():
        return {"integrity": f"no registry at {registry_path}", "passed": False}, []
    with Registry(registry_path, create=False) as registry:
        integrity = registry.integrity_check()
        matches = [dataclasses.asdict(m) for m in registry.matches()]
        files = check_runs(run_dirs, registry)
    keys = [m["key"] for m in matches]
    passed = (integrity == "ok" and not files["bad_checkpoints"]
              and not files["bad_policy_files"] and not files["temporary_files_left"])
    return {"integrity": integrity, "matches": len(matches), "keys_digest": keys_digest(keys),
            **files, "passed": passed}, matches


def check_resumed(run_dir: Path | Sequence[Path], registry_path: Path,
                  before: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The checks once the killed run (or population) is resumed to its end, against the
    matches ``before``."""
    from league.registry import Match, Registry

    run_dirs = [run_dir] if isinstance(run_dir, Path) else list(run_dir)
    with Registry(registry_path, create=False) as registry:
        integrity = registry.integrity_check()
        now = {m.key: m for m in registry.matches()}
        counts = Counter(registry.match_keys())
        files = check_runs(run_dirs, registry)
    lost = [m["key"] for m in before if m["key"] not in now]
    twice = [m["key"] for m in before if counts[m["key"]] > 1]
    changed = [m["key"] for m in before if m["key"] in now
               and not Match(**m).same_result(now[m["key"]])]
    present = sum(1 for m in before if counts[m["key"]] == 1)
    grew = len(now) >= len(before)
    temporary = files["temporary_files"] + files["temporary_files_left"]
    done = all(finished(d) for d in run_dirs)
    passed = (integrity == "ok" and present == len(before) and not lost and not twice
              and not changed and grew and done and not files["bad_checkpoints"]
              and not files["bad_policy_files"] and not temporary)
    return {"integrity": integrity, "matches": len(now), "matches_before": len(before),
            "keys_before_present_once": present, "keys_lost": lost[:20],
            "keys_lost_count": len(lost), "keys_twice": twice[:20], "results_changed": changed[:20],
            "match_count_grew": grew, "new_matches": len(now) - len(before),
            "finished": done, **files, "passed": passed}


def read_kill_record(run_dir: Path) -> dict[str, Any] | None:
    """The kill's record kept in the run folder, None when there is none."""
    path = run_dir / KILL_RECORD
    return json.loads(path.read_text()) if path.is_file() else None


def train(run_dir: Path, config: str, db: Path, steps: int | None,
          kill_after: float) -> tuple[list[dict[str, Any]], dict[str, Any] | None]:
    """Train ``run_dir`` to its end (killed once ``kill_after`` seconds in, when it is > 0 and
    no kill is on record), with the kill's checks; the training sessions run now and the kill's
    record (None: none)."""
    sessions = []
    record = read_kill_record(run_dir)
    if not finished(run_dir):
        if kill_after > 0 and record is None:
            command = train_command(run_dir, config, db, steps)
            outcome = run_until_killed(command, run_dir, registry_of(run_dir, db), kill_after)
            sessions.append(outcome)
            record = {"kill": outcome}
            if outcome["killed"]:
                checks, matches = check_killed(run_dir, registry_of(run_dir, db))
                record.update(before=checks, matches_before=matches)
            files.write_json_atomic(run_dir / KILL_RECORD, record)
        if not finished(run_dir):
            sessions.append(run_training(train_command(run_dir, config, db, steps)))
    if record is not None and "matches_before" in record and "after" not in record:
        record["after"] = check_resumed(run_dir, registry_of(run_dir, db),
                                        record["matches_before"])
        files.write_json_atomic(run_dir / KILL_RECORD, record)
    return sessions, record


def kill_summary(record: dict[str, Any] | None) -> dict[str, Any]:
    """The kill's record for the results (without the stored matches), with ``passed``."""
    if record is None:
        return {"killed": False, "passed": False,
                "note": f"no kill on record ({KILL_RECORD}): the run was not trained by this "
                        f"script with --kill-after > 0"}
    out = {k: v for k, v in record.items() if k != "matches_before"}
    out["killed"] = bool(record["kill"]["killed"])
    out["passed"] = bool(out["killed"] and record.get("before", {}).get("passed")
                         and record.get("after", {}).get("passed"))
    return out


# -- tournaments -------------------------------------------------------------------------------
def snapshots(card: dict[str, Any]) -> list[Entrant]:
    """The run's snapshot members, oldest (generation 1) first, from its run card."""
    return [Entrant(s["name"], s["file"], k, int(s["steps"]))
            for k, s in enumerate(card["league"]["snapshot_members"], 1)]


def tournament(a: Entrant, b: Entrant, episodes: int, settings: dict[str, Any], db: Any,
               registry: Any, command: str) -> dict[str, Any]:
    """``a`` against ``b`` (``league.tournament.run``), stored in the episode database ``db``
    and imported into ``registry``; its figures, printed as a table."""
    from league.stats import format_match
    from league.tournament import TournamentConfig, run
    from league.tournament_import import import_tournament

    config = TournamentConfig(episodes=episodes, **settings)
    result = run([a.policy, b.policy], config, db=db, meta={"command": command})
    summary = import_tournament(registry, db, [result.tournament_id],
                                names={a.policy: a.name, b.policy: b.name})
    print(f"\n{a.name} against {b.name}: {episodes} episodes in {result.wall_seconds:.0f} s")
    print(format_match(result.stats))
    return {"latest": a.name, "opponent": b.name, "opponent_generation": b.generation,
            "opponent_steps": b.steps, **result.stats.to_dict(),
            "wall_seconds": result.wall_seconds,
            "tournament_id": result.tournament_id, "imported_matches": summary.added}


def tournaments(members: Sequence[Entrant], episodes: int, earlier_episodes: int,
                settings: dict[str, Any], db: Any, registry: Any,
                command: str) -> dict[str, Any]:
    """The latest member against the first, the scripted dribbler and each other earlier one."""
    latest, first = members[-1], members[0]
    out: dict[str, Any] = {"first": None, "earlier": []}
    if len(members) > 1:
        out["first"] = tournament(latest, first, episodes, settings, db, registry, command)
    out["scripted"] = tournament(latest, Entrant("scripted", "scripted"), episodes, settings, db,
                                 registry, command)
    for member in members[1:-1]:
        out["earlier"].append(tournament(latest, member, earlier_episodes, settings, db,
                                         registry, command))
    return out


def not_beaten(matches: dict[str, Any]) -> list[dict[str, Any]]:
    """The latest member against each earlier one (the first included): M, its interval and
    whether the earlier member beat it (M below 50 %; no decisive episode: not beaten)."""
    rows = [m for m in [matches["first"], *matches["earlier"]] if m is not None]
    return [{"member": m["opponent"], "generation": m["opponent_generation"],
             "episodes": m["episodes"], "decisive": m["decisive"], "m": m["m"],
             "ci_low": m["ci_low"], "ci_high": m["ci_high"],
             "beaten": m["m"] is not None and m["m"] < BEATEN_BELOW}
            for m in rows]


# -- ratings -----------------------------------------------------------------------------------
def _ranks(values: Sequence[float]) -> np.ndarray:
    """Ranks from 0, ties given their mean rank."""
    x = np.asarray(values, dtype=np.float64)
    ranks = np.empty(len(x))
    ranks[np.argsort(x, kind="stable")] = np.arange(len(x))
    for value in np.unique(x):
        ranks[x == value] = ranks[x == value].mean()
    return ranks


def spearman(x: Sequence[float], y: Sequence[float]) -> float | None:
    """Spearman's rank correlation (None for fewer than two points or a constant series)."""
    if len(x) < 2:
        return None
    rx, ry = _ranks(x), _ranks(y)
    if rx.std() == 0 or ry.std() == 0:
        return None
    return float(np.corrcoef(rx, ry)[0, 1])


def ratings_over_generations(members: Sequence[Entrant], registry: Any) -> dict[str, Any]:
    """Each snapshot's rating against its generation and steps, and whether they rise."""
    ratings, z = registry.ratings(), registry.rating_config.z
    rows = [{"generation": m.generation, "member": m.name, "steps": m.steps,
             "mu": ratings[m.name].mu, "sigma": ratings[m.name].sigma,
             "conservative": ratings[m.name].conservative(z)} for m in members]
    rho = spearman([r["generation"] for r in rows], [r["mu"] for r in rows])
    first, latest = rows[0]["mu"], rows[-1]["mu"]
    return {"z": z, "generations": rows, "spearman_generation_mu": rho, "first_mu": first,
            "latest_mu": latest,
            "rising": rho is not None and rho > 0 and latest > first}


def plot(registry: Any, run_dir: Path, out: Path) -> Path:
    """The league figure (ratings against steps, the payoff matrix) with the run's payoff
    settings."""
    from league.payoff import PayoffTable
    from league.plots import plot_league
    from league.train_config import RUN_CONFIG, load_league_train_config

    payoff = PayoffTable(load_league_train_config(run_dir / RUN_CONFIG).league.payoff)
    from league.nash import empirical_win_probs, nash_averaging

    members, matches, ratings = registry.snapshot()
    payoff.add_matches(matches)
    names = [m.name for m in members]
    nash = nash_averaging(names, empirical_win_probs(names, matches))
    return plot_league(members, ratings, payoff, out, registry.rating_config.z, nash)


# -- the summary -------------------------------------------------------------------------------
def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f} %"


def print_summary(result: dict[str, Any]) -> None:
    """The figures in a few lines: training, the kill, the matches, the ratings, the aims."""
    from league.stats import format_grid

    t = result["training"]
    print(f"\ntraining: {t['steps']:,} steps in {t['wall_clock']} ({t['wall_minutes']:.1f} min, "
          f"{t['resumes']} resumes), {t['snapshots']} snapshots")
    kill = result["kill"]
    print(f"kill: {'killed' if kill['killed'] else 'not killed'}; checks "
          f"{'passed' if kill['passed'] else 'NOT passed'}"
          + (f" ({kill['after']['matches_before']} matches before the kill, "
             f"{kill['after']['keys_before_present_once']} there once after the resume, "
             f"{kill['after']['matches']} in all)" if "after" in kill else ""))
    rows = [["against", "episodes", "decisive", "M", "95 % interval"]]
    m = result["matches"]
    for row in [x for x in [m["first"], m["scripted"], *m["earlier"]] if x is not None]:
        interval = ("-" if row["ci_low"] is None
                    else f"{_pct(row['ci_low'])} - {_pct(row['ci_high'])}")
        rows.append([row["opponent"], str(row["episodes"]), str(row["decisive"]), _pct(row["m"]),
                     interval])
    print(f"\n{result['latest']['name']} (the latest member):\n{format_grid(rows)}")
    r = result["ratings"]
    rows = [["generation", "member", "steps", "mu", "sigma", f"mu - {r['z']:g} sigma"]]
    rows += [[str(g["generation"]), g["member"], f"{g['steps']:,}", f"{g['mu']:.2f}",
              f"{g['sigma']:.2f}", f"{g['conservative']:.2f}"] for g in r["generations"]]
    rho = r["spearman_generation_mu"]
    print(f"\n{format_grid(rows)}\nSpearman (generation, mu): "
          f"{'-' if rho is None else f'{rho:.3f}'}; rising: {r['rising']}")


# -- a population (issue 35) ------------------------------------------------------------------
#: Issue 35's aims on a population's run, as (low, high).
POPULATION_AIMS = {
    "wall_minutes": (None, 240.0), "main_generations": (10, None),
    "spearman_generation_mu": (0.9, None), "min_m_vs_earlier_main": (0.60, None),
    "min_m_vs_exploiters": (0.60, None), "m_vs_ppo_dribble": (0.60, None),
    "exploiter_best_win_rate": (None, 0.40), "nash_weight_largest": (1, None),
    "suite_opponents_below_shipped": (None, 0), "suite_max_fall_rate": (None, 0.10),
    "kill_checks_passed": (1, None)}
#: The tournaments' and the suite's results, kept in the main agent's run folder as they come,
#: so that the script run again (a session ended) plays only what is missing.
CACHE = "benchmark_matches.json"
#: Where --record writes a population's results and figure.
POPULATION_RESULTS = REPO / "benchmarks" / "results" / "selfplay.json"
POPULATION_FIGURE = REPO / "docs" / "figures" / "selfplay.png"
#: The shipped name of the final main agent, and the dribbler it is judged against.
SHIPPED_NAME = "league-dribble"
SHIPPED_REFERENCE = "ppo-dribble"
EXPLOITER_ROLES = ("main_exploiter", "league_exploiter")


def population_command(config: Path) -> list[str]:
    """``soccer-marl league population CONFIG``: every learner trains on, or resumes."""
    return cli_command(["league", "population", str(config)])


def kill_due_population(planned: Sequence[Any], registry: Path, elapsed: float,
                        kill_after: float) -> bool:
    """Whether the population is to be killed now: ``kill_after`` seconds in, every learner
    past its first checkpoint with a league game recorded (the exploiters running), and the
    main agent mid-way between checkpoints (:func:`kill_due` on its own keys)."""
    import sqlite3

    from league.registry import Registry, RegistryError
    from soccer_marl.training import checkpoints

    if elapsed < kill_after or not registry.is_file():
        return False
    try:
        with Registry(registry, create=False) as r:
            keys = r.match_keys("league:")
            snapshot = {m.name for m in r.members()}
    except (OSError, RegistryError, sqlite3.Error):  # still being made
        return False
    for p in planned:
        found = checkpoints.checkpoints(p.run_dir)
        mine = [int(k.split(":")[-3]) for k in keys if k.startswith(f"league:{p.name}:")]
        if not found or not mine:
            return False
        if p.config.role == "main" and not (f"{p.name}-g1" in snapshot
                                            and max(mine) > max(found)):
            return False
    return True


def train_population(config: Path, planned: Sequence[Any], registry: Path,
                     kill_after: float) -> tuple[list[dict[str, Any]], dict[str, Any] | None]:
    """Train the population to its end (killed once, ``kill_after`` seconds in, when that is
    > 0 and no kill is on record in the main agent's folder), with the kill's checks over
    every learner's folder; the sessions run now and the kill's record."""
    run_dirs = [p.run_dir for p in planned]
    home = run_dirs[0]
    sessions = []
    record = read_kill_record(home)
    command = population_command(config)
    if not all(finished(d) for d in run_dirs):
        if kill_after > 0 and record is None:
            outcome = run_until_killed(command, home, registry, kill_after,
                                       due=lambda elapsed: kill_due_population(
                                           planned, registry, elapsed, kill_after))
            sessions.append(outcome)
            record = {"kill": outcome}
            if outcome["killed"]:
                checks, matches = check_killed(run_dirs, registry)
                record.update(before=checks, matches_before=matches)
            files.write_json_atomic(home / KILL_RECORD, record)
        if not all(finished(d) for d in run_dirs):
            sessions.append(run_training(command))
    if record is not None and "matches_before" in record and "after" not in record:
        record["after"] = check_resumed(run_dirs, registry, record["matches_before"])
        files.write_json_atomic(home / KILL_RECORD, record)
    return sessions, record


def latest_self(card: dict[str, Any], run_dir: Path) -> Entrant:
    """A learner's final self (``learner.pt``) as an entrant under its member name."""
    from league.trainer import LATEST

    return Entrant(card["league"]["learner"], str((run_dir / LATEST).resolve()), None,
                   int(card["steps"]))


class Cache:
    """Results by key, in a JSON file written atomically after every new one."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.data: dict[str, Any] = json.loads(path.read_text()) if path.is_file() else {}

    def get(self, key: str, make: Any) -> Any:
        if key not in self.data:
            self.data[key] = make()
            files.write_json_atomic(self.path, self.data)
        return self.data[key]


def population_tournaments(final: Entrant, earlier: Sequence[Entrant],
                           exploiters: Sequence[Entrant], args: argparse.Namespace,
                           settings: dict[str, Any], cache: Cache, db: Any, registry: Any,
                           command: str) -> dict[str, Any]:
    """The final main agent against the shipped dribbler, the scripted one (``--episodes``
    each), every earlier main generation and every exploiter entrant (``--earlier-episodes``
    each), from the cache where it holds them."""

    def play(b: Entrant, episodes: int) -> dict[str, Any]:
        key = f"{final.name}|{b.name}|{b.policy}|{episodes}|{json.dumps(settings, sort_keys=True)}"
        return cache.get(key, lambda: tournament(final, b, episodes, settings, db, registry,
                                                 command))

    return {"ppo_dribble": play(Entrant(SHIPPED_REFERENCE, SHIPPED_REFERENCE), args.episodes),
            "scripted": play(Entrant("scripted", "scripted"), args.episodes),
            "earlier_main": [play(m, args.earlier_episodes) for m in earlier],
            "exploiters": [play(e, args.earlier_episodes) for e in exploiters]}


def population_suite(final: Entrant, args: argparse.Namespace, cache: Cache) -> dict[str, Any]:
    """The final main agent on the opponent suite, the shipped dribbler beside it as the
    reference (the same seeds), from the cache where it holds it."""
    from league.suite import SuiteConfig, format_suite, run_suite

    env = {} if args.max_steps is None else {"max_steps": args.max_steps}
    config = SuiteConfig(episodes=args.suite_episodes, seed=args.seed, workers=args.workers,
                         env=env)
    key = f"suite|{final.policy}|{json.dumps(dataclasses.asdict(config), sort_keys=True)}"

    def play() -> dict[str, Any]:
        result = run_suite(final.policy, config, reference=SHIPPED_REFERENCE)
        print(format_suite(result))
        return result.to_dict()

    return cache.get(key, play)


def suite_figures(suite: dict[str, Any]) -> dict[str, Any]:
    """Per opponent the final main's dribble rate and falls beside the shipped dribbler's."""
    rows = {}
    for opponent, row in suite["opponents"].items():
        ref = row["reference"]
        rows[opponent] = {"dribble_rate": row["policy"]["player"]["dribble_rate"],
                          "fall_rate": row["policy"]["player"]["fall_rate"],
                          "shipped_dribble_rate": (None if ref is None
                                                   else ref["player"]["dribble_rate"])}
    below = [o for o, r in rows.items() if r["shipped_dribble_rate"] is not None
             and r["dribble_rate"] < r["shipped_dribble_rate"]]
    return {"opponents": rows, "below_shipped": below,
            "max_fall_rate": max(r["fall_rate"] for r in rows.values())}


def nash_over(members: Sequence[Entrant], registry: Any) -> dict[str, Any]:
    """Nash averaging over the main generations' matches with each other."""
    from league.nash import empirical_win_probs, nash_averaging

    names = [m.name for m in members]
    nash = nash_averaging(names, empirical_win_probs(names, registry.matches()))
    weights = {n: nash.weight(n) for n in names}
    return {"weights": weights, "scores": {n: nash.score(n) for n in names},
            "largest": max(weights, key=weights.__getitem__)}


def ship(final: Entrant, card: dict[str, Any], figures: dict[str, Any]) -> list[Path]:
    """The final main agent as ``policies/shipped/league-dribble.pt`` with its card: the main
    agent's run card and the member's lineage, steps and figures."""
    import shutil

    from soccer_marl.files import atomic_path
    from soccer_marl.training.run_card import write_yaml

    shipped = REPO / "policies" / "shipped"
    target = shipped / f"{SHIPPED_NAME}.pt"
    with atomic_path(target) as tmp:
        shutil.copyfile(final.policy, tmp)
    lineage = [m["name"] for m in card["league"]["snapshot_members"]
               if m["steps"] <= (final.steps or 0)]
    shipped_card = {**card, "shipped": {"member": final.name, "generation": final.generation,
                                        "steps": final.steps, "parents": lineage[:-1][::-1],
                                        "figures": figures}}
    return [target, write_yaml(shipped / f"{SHIPPED_NAME}.run.yaml", shipped_card)]


def _learner_figures(role: str, card: dict[str, Any]) -> dict[str, Any]:
    return {"role": role, "steps": card["steps"], "wall_seconds": card["wall_seconds"],
            "wall_clock": card["wall_clock"], "resumes": card.get("resumes"),
            "snapshots": len(card["league"]["snapshot_members"]),
            "commit": card.get("git", {}).get("commit"), "run_command": card.get("command")}


def _m(row: dict[str, Any] | None) -> float | None:
    return None if row is None else row["m"]


def main_population(args: argparse.Namespace, command: str) -> int:
    """A population's run, its kill, tournaments, Nash, suite, aims (and --ship)."""
    from league.db import EpisodeDB
    from league.population import load_population, plan
    from league.registry import Registry

    out = args.json or (POPULATION_RESULTS if args.record else DEFAULT_OUT)
    figure = args.figure or (POPULATION_FIGURE if args.record else DEFAULT_FIGURE)
    population = load_population(args.population)
    planned = plan(population)
    if args.skip_training and not all(finished(p.run_dir) for p in planned):
        raise SystemExit(f"--skip-training: not every learner of {args.population} has "
                         f"finished (run.yaml)")
    mains = [p for p in planned if p.config.role == "main"]
    if len(mains) != 1:
        raise SystemExit(f"{args.population}: the benchmark judges one main agent, the "
                         f"population has {len(mains)}")
    main = mains[0]
    planned = [main, *[p for p in planned if p is not main]]
    registry_path = Path(main.config.registry)
    sessions, record = train_population(Path(args.population), planned, registry_path,
                                        args.kill_after)
    cards = {p.name: yaml.safe_load((p.run_dir / "run.yaml").read_text()) for p in planned}
    generations = snapshots(cards[main.name])
    if not generations:
        raise SystemExit(f"{main.run_dir} holds no snapshot member: nothing to play")
    final, earlier = generations[-1], generations[:-1]
    exploiters = [e for p in planned if p.config.role in EXPLOITER_ROLES
                  for e in [*snapshots(cards[p.name]), latest_self(cards[p.name], p.run_dir)]]
    settings = {"seed": args.seed, "workers": args.workers,
                "env": {} if args.max_steps is None else {"max_steps": args.max_steps}}
    cache = Cache(main.run_dir / CACHE)
    with Registry(registry_path, create=False) as registry, EpisodeDB(args.episode_db) as db:
        registry.add_member(SHIPPED_REFERENCE, SHIPPED_REFERENCE, kind="permanent",
                            exist_ok=True)  # rated with the members from its matches on
        matches = population_tournaments(final, earlier, exploiters, args, settings, cache, db,
                                         registry, command)
        ratings = ratings_over_generations(generations, registry)
        nash = nash_over(generations, registry)
        print(f"\nwrote {plot(registry, main.run_dir, figure)}")
    suite = suite_figures(population_suite(final, args, cache))
    kill = kill_summary(record)
    exploiter_ms = [_m(row) for row in matches["exploiters"]]
    gated = [m for m in cards[main.name]["league"]["snapshot_members"]
             if not str(m.get("reason", "")).startswith("every")]
    values = {
        "wall_minutes": max(c["wall_seconds"] for c in cards.values()) / 60,
        "main_generations": len(gated),
        "spearman_generation_mu": ratings["spearman_generation_mu"],
        "min_m_vs_earlier_main": min((_m(r) for r in matches["earlier_main"]
                                      if _m(r) is not None), default=None),
        "min_m_vs_exploiters": min((m for m in exploiter_ms if m is not None), default=None),
        "m_vs_ppo_dribble": _m(matches["ppo_dribble"]),
        "exploiter_best_win_rate": max((1 - m for m in exploiter_ms if m is not None),
                                       default=None),
        "nash_weight_largest": nash["largest"] == final.name,
        "suite_opponents_below_shipped": len(suite["below_shipped"]),
        "suite_max_fall_rate": suite["max_fall_rate"], "kill_checks_passed": kill["passed"]}
    result: dict[str, Any] = {
        "command": command, "population": str(args.population), "registry": str(registry_path),
        "episode_db": str(args.episode_db), "seed": args.seed, "figure": str(figure),
        "training": {"sessions": sessions, "skipped": not sessions,
                     "learners": {p.name: _learner_figures(p.config.role, cards[p.name])
                                  for p in planned}},
        "kill": kill, "final": dataclasses.asdict(final), "matches": matches,
        "ratings": ratings, "nash": nash, "suite": suite,
        "gated_generations": [m["name"] for m in gated]}
    aims = common.check_aims(values, POPULATION_AIMS)
    if args.ship:
        for path in ship(final, cards[main.name], {"aims": aims, "suite": suite}):
            print(f"shipped {final.name} as {path}")
        result["shipped"] = final.name
    return conclude(result, aims, out, print_population)


def conclude(result: dict[str, Any], aims: dict[str, Any], out: Path,
             summary: Callable[[dict[str, Any]], None]) -> int:
    """The results with their aims and the machine written to ``out``, the summary printed;
    the exit status (1: an aim not met)."""
    result["aims"] = aims
    result["machine"] = common.machine_info()
    files.write_json_atomic(out, result)
    summary(result)
    print(f"\nwrote {out}")
    unmet = [f"{name} ({aim['value']})" for name, aim in aims.items() if not aim["met"]]
    print("every aim met" if not unmet else f"aims NOT met: {', '.join(unmet)}")
    return 0 if not unmet else 1


def print_population(result: dict[str, Any]) -> None:
    """A population's figures in a few lines: learners, kill, matches, Nash, suite."""
    from league.stats import format_grid

    for name, t in result["training"]["learners"].items():
        print(f"{name}: {t['steps']:,} steps in {t['wall_clock']}, {t['snapshots']} snapshots, "
              f"{t['resumes']} resumes")
    kill = result["kill"]
    print(f"kill: {'killed' if kill['killed'] else 'not killed'}; checks "
          f"{'passed' if kill['passed'] else 'NOT passed'}")
    m = result["matches"]
    rows = [["against", "episodes", "decisive", "M"]]
    for row in [m["ppo_dribble"], m["scripted"], *m["earlier_main"], *m["exploiters"]]:
        rows.append([row["opponent"], str(row["episodes"]), str(row["decisive"]), _pct(row["m"])])
    print(f"\n{result['final']['name']} (the final main agent):\n{format_grid(rows)}")
    nash = result["nash"]
    print("Nash weights of the main generations: " + ", ".join(
        f"{n} {w:.3f}" for n, w in nash["weights"].items()))
    rows = [["opponent", "dribbles", f"{SHIPPED_REFERENCE} dribbles", "falls"]]
    for o, r in result["suite"]["opponents"].items():
        rows.append([o, _pct(r["dribble_rate"]), _pct(r["shipped_dribble_rate"]),
                     _pct(r["fall_rate"])])
    print(f"\nsuite:\n{format_grid(rows)}")


# -- the command -------------------------------------------------------------------------------
def _even(text: str) -> int:
    """An argparse type: an even number of episodes, at least 2."""
    from soccer_marl.arguments import positive_int

    value = positive_int(text)
    if value % 2:
        raise argparse.ArgumentTypeError(f"must be even (sides swapped in pairs), got {value}")
    return value


def parse(argv: list[str] | None) -> argparse.Namespace:
    """The options, checked before any work."""
    from league.db import DEFAULT_DB
    from league.league_cli import registry_path
    from soccer_marl.arguments import (
        Parser,
        non_negative_int,
        output_dir,
        output_file,
        positive_int,
    )

    parser = Parser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--population", type=Path,
                        help="a population config (configs/league/population.yaml): issue 35's "
                             "benchmark of its main agent (without it: one league run, issue "
                             "12's)")
    parser.add_argument("--config", default=DEFAULT_CONFIG,
                        help="league training config of a fresh run")
    parser.add_argument("--out", type=output_dir, default=DEFAULT_RUN, help="the run folder")
    parser.add_argument("--db", type=registry_path(False), default=DEFAULT_REGISTRY,
                        help="the league registry of a fresh run")
    parser.add_argument("--steps", type=positive_int, help="training budget (default: the "
                                                          "config's)")
    parser.add_argument("--kill-after", type=float, default=1200.0,
                        help="seconds into the training to SIGKILL it (0: no kill)")
    parser.add_argument("--skip-training", action="store_true",
                        help="use the finished run in --out as it is")
    parser.add_argument("--episodes", type=_even, default=500,
                        help="episodes against the first member and the scripted dribbler")
    parser.add_argument("--earlier-episodes", type=_even, default=500,
                        help="episodes against each other earlier member")
    parser.add_argument("--suite-episodes", type=_even, default=500,
                        help="--population: the final main agent's episodes per suite opponent")
    parser.add_argument("--ship", action="store_true",
                        help=f"--population: ship the final main agent as {SHIPPED_NAME} "
                             f"(policies/shipped/, with its card)")
    parser.add_argument("--max-steps", type=positive_int,
                        help="tournament episodes' max_steps (default: the dribble's)")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="tournament seed")
    parser.add_argument("--workers", type=positive_int, default=2, help="tournament processes")
    parser.add_argument("--episode-db", type=Path, default=Path(DEFAULT_DB),
                        help="the tournaments' episode database")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--record", action="store_true",
                       help="write benchmarks/results/league.json and docs/figures/league.png")
    where.add_argument("--json", type=output_file(".json"), help="write the results here")
    parser.add_argument("--figure", type=output_file(".png", ".pdf", ".svg"),
                        help=f"the league figure (default: {DEFAULT_FIGURE}, with --record "
                             f"docs/figures/league.png)")
    args = parser.parse_args(argv)
    if args.kill_after < 0 or not np.isfinite(args.kill_after):
        parser.error(f"argument --kill-after: must be at least 0, got {args.kill_after:g}")
    if args.population is not None:
        if not (args.population.is_file() or (REPO / "configs" / args.population).is_file()):
            parser.error(f"argument --population: no population config {args.population}")
    elif args.ship:
        parser.error("--ship needs --population (the final main agent is what ships)")
    elif args.skip_training and not finished(args.out):
        parser.error(f"--skip-training: no finished league run (run.yaml) in {args.out}")
    try:
        from league.db import check_database_path

        check_database_path(args.episode_db)
    except ValueError as exc:
        parser.error(f"argument --episode-db: {exc}")
    return args


def main(argv: list[str] | None = None) -> int:
    from league.db import EpisodeDB
    from league.registry import Registry

    args = parse(argv)
    command = " ".join(["python", "benchmarks/selfplay.py",
                        *(argv if argv is not None else sys.argv[1:])])
    if args.population is not None:
        return main_population(args, command)
    out = args.json or (RESULTS if args.record else DEFAULT_OUT)
    figure = args.figure or (FIGURE if args.record else DEFAULT_FIGURE)
    run_dir: Path = args.out
    # with --skip-training the run is finished (parse checked it): train() only completes
    # the checks of a kill on record
    sessions, record = train(run_dir, args.config, args.db, args.steps, args.kill_after)
    card = yaml.safe_load((run_dir / "run.yaml").read_text())
    members = snapshots(card)
    if not members:
        raise SystemExit(f"{run_dir} holds no snapshot member: nothing to play")
    registry_path = Path(card["league"]["registry"])
    settings = {"seed": args.seed, "workers": args.workers,
                "env": {} if args.max_steps is None else {"max_steps": args.max_steps}}
    with Registry(registry_path, create=False) as registry, EpisodeDB(args.episode_db) as db:
        matches = tournaments(members, args.episodes, args.earlier_episodes, settings, db,
                              registry, command)
        ratings = ratings_over_generations(members, registry)
        learner = registry.ratings()[card["league"]["learner"]]
        ratings["learner"] = {"member": card["league"]["learner"], "steps": card["steps"],
                              "mu": learner.mu, "sigma": learner.sigma,
                              "conservative": learner.conservative(ratings["z"])}
        print(f"\nwrote {plot(registry, run_dir, figure)}")
    kill = kill_summary(record)
    earlier = not_beaten(matches)
    latest = members[-1]
    result: dict[str, Any] = {
        "command": command, "run": str(run_dir), "registry": str(registry_path),
        "episode_db": str(args.episode_db), "seed": args.seed, "figure": str(figure),
        "training": {"sessions": sessions, "skipped": not sessions, "steps": card["steps"],
                     "wall_seconds": card["wall_seconds"],
                     "wall_minutes": card["wall_seconds"] / 60,
                     "wall_clock": card["wall_clock"],
                     "steps_per_second": card["steps_per_second"],
                     "resumes": card.get("resumes"), "commit": card.get("git", {}).get("commit"),
                     "run_command": card.get("command"), "snapshots": len(members)},
        "kill": kill,
        "latest": {**dataclasses.asdict(latest), "learner_steps": card["steps"]},
        "matches": matches, "earlier_members": earlier, "ratings": ratings,
    }
    values = {"wall_minutes": result["training"]["wall_minutes"],
              "m_vs_first": None if matches["first"] is None else matches["first"]["m"],
              "m_vs_scripted": matches["scripted"]["m"],
              "earlier_members_beating_latest": sum(e["beaten"] for e in earlier),
              "ratings_rising": ratings["rising"], "kill_checks_passed": kill["passed"]}
    return conclude(result, common.check_aims(values, AIMS), out, print_summary)


if __name__ == "__main__":
    sys.exit(main())
