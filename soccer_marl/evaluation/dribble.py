"""``soccer-marl eval dribble``: a dribble policy under the paper's protocol (section 5.3).

The paper evaluated its learner inside its training environment: the learner attacks +x from
the learner's spawn, the opponent is driven by the environment and respawned when it falls or
leaves 1.2 times the area, and the episode ends when the ball leaves the area, the learner falls
or leaves it, or at the time limit. M is the learner's dribbles over both sides' dribbles (the
decisive episodes only); the summary leads with the per-episode figures, shares of all episodes:
each side's dribble rate with Wilson's 95 % interval, the time-outs, the learner's falls and
exits from the area, the ball over a side line.
Tournaments (``soccer-marl tournament``) play both sides from balanced spawns and end an
episode at either robot's first fall; this evaluation gives the paper's figure beside them.

Episodes are seeded ``seed, seed + 1, ...``, a learned policy acts with its mean action, and
the walking engines keep their perception noise.
"""

from __future__ import annotations

import argparse
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from soccer_marl.console import counted
from soccer_marl.envs.infos import outcome_name
from soccer_marl.rollout import play
from soccer_marl.skills import is_normalized

#: The outcomes that decide an episode.
DECISIVE = ("dribbled", "opponent_dribbled")


@dataclass(frozen=True)
class DribbleEpisode:
    """One episode: its seed, how it ended and its length in policy steps."""

    seed: int
    outcome: str
    steps: int


_WORKER: dict[str, Any] = {}


def _start(policy: str, opponent: str, env_config: dict[str, Any]) -> None:
    from policies import make_policy
    from soccer_marl.envs.parallel_env import SoccerEnv

    learner = make_policy(policy, task="dribble")
    _WORKER["policy"] = learner
    _WORKER["env"] = SoccerEnv("dribble", opponent=opponent,
                               normalized_actions=is_normalized(learner), **env_config)


def _episode(seed: int) -> DribbleEpisode:
    env, policy = _WORKER["env"], _WORKER["policy"]
    episode = play(env, {"blue": policy}, seed=seed)
    return DribbleEpisode(seed, outcome_name(episode.infos["blue"]), episode.steps)


def evaluate(policy: str, opponent: str = "scripted", episodes: int = 500, seed: int = 0,
             workers: int = 1, env_config: dict[str, Any] | None = None,
             progress: bool = True) -> list[DribbleEpisode]:
    """``episodes`` episodes of ``policy`` (a name or file) against ``opponent`` inside the
    environment, on seeds ``seed ...``, over ``workers`` processes (1: this one)."""
    from soccer_marl.console import progress_bar
    from soccer_marl.workers import WorkerPool, check_not_bootstrapping

    if episodes < 1:
        raise ValueError(f"episodes must be at least 1, got {episodes}")
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    config = dict(env_config or {})
    seeds = list(range(seed, seed + episodes))
    results: list[DribbleEpisode] = []
    with progress_bar(episodes, f"{policy} vs {opponent}", "episode", progress) as bar:
        if workers == 1:
            _start(policy, opponent, config)
            try:
                for s in seeds:
                    results.append(_episode(s))
                    bar.update()
            finally:
                _WORKER.pop("env").close()
            return results
        check_not_bootstrapping("soccer_marl.evaluation.dribble.evaluate")
        _start(policy, opponent, config)  # checks the policy and the config here first
        _WORKER.pop("env").close()
        with WorkerPool(workers, initializer=_start, initargs=(policy, opponent, config)) as pool:
            for episode in pool.unordered(_episode, seeds, chunk=4):
                results.append(episode)
                bar.update()
    return sorted(results, key=lambda e: e.seed)


def summarize(episodes: Sequence[DribbleEpisode]) -> dict[str, Any]:
    """The per-episode figures: the learner's and the opponent's dribbles as shares of all
    episodes with Wilson's 95 % intervals, and the shares of time-outs, the learner's falls, the
    learner leaving the area and the ball over a side line (the opponent is respawned, so its
    falls end no episode); the paper's M with Wilson's 95 % interval over the decisive episodes;
    the mean duration of each side's dribbles and the count of every outcome."""
    from soccer_marl.intervals import share, wilson_interval

    counts = Counter(e.outcome for e in episodes)
    won, lost = counts["dribbled"], counts["opponent_dribbled"]
    decisive = won + lost
    n = len(episodes)
    interval = wilson_interval(won, decisive)

    def mean_steps(outcome: str) -> float | None:
        steps = [e.steps for e in episodes if e.outcome == outcome]
        return sum(steps) / len(steps) if steps else None

    def rate(key: str, count: int) -> dict[str, float | None]:
        ci = wilson_interval(count, n)
        return {key: share(count, n), f"{key}_ci_low": ci[0] if ci else None,
                f"{key}_ci_high": ci[1] if ci else None}

    return {"episodes": n, "dribbles": won, "opponent_dribbles": lost, "decisive": decisive,
            **rate("dribble_rate", won), **rate("opponent_dribble_rate", lost),
            "decisive_rate": share(decisive, n),
            "time_out_rate": share(counts["time_limit"], n),
            "fall_rate": share(counts["fell"], n), "out_rate": share(counts["out"], n),
            "ball_out_rate": share(counts["ball_out"], n),
            "m": won / decisive if decisive else None,
            "ci_low": interval[0] if interval else None,
            "ci_high": interval[1] if interval else None,
            "mean_dribble_steps": mean_steps("dribbled"),
            "mean_opponent_dribble_steps": mean_steps("opponent_dribbled"),
            "outcomes": dict(sorted(counts.items()))}


def format_summary(policy: str, opponent: str, summary: dict[str, Any]) -> str:
    """A few lines for the terminal: the per-episode figures first, then the paper's M."""

    def pct(value: float | None) -> str:
        return "-" if value is None else f"{100 * value:.1f}%"

    def num(value: float | None) -> str:
        return "-" if value is None else f"{value:.1f}"

    def rate(key: str, count: int) -> str:
        return (f"{count} ({pct(s[key])} of all episodes) [{pct(s[key + '_ci_low'])}, "
                f"{pct(s[key + '_ci_high'])}]")

    s = summary
    ends = ", ".join(f"{name} {count}" for name, count in s["outcomes"].items())
    paper = "-" if s["m"] is None else f"{pct(s['m'])} [{pct(s['ci_low'])}, {pct(s['ci_high'])}]"
    return (f"{policy} against {opponent} (the paper's protocol, the opponent respawned), "
            f"{counted(s['episodes'], 'episode')}:\n"
            f"  dribbles [95% CI]: policy {rate('dribble_rate', s['dribbles'])}\n"
            f"                     {opponent} "
            f"{rate('opponent_dribble_rate', s['opponent_dribbles'])}\n"
            f"  of all episodes: time-outs {pct(s['time_out_rate'])}, policy fell "
            f"{pct(s['fall_rate'])}, policy out of the area {pct(s['out_rate'])}, ball out "
            f"{pct(s['ball_out_rate'])}\n"
            f"  paper's M (decisive only) {paper} over {s['decisive']} decisive episodes "
            f"({pct(s['decisive_rate'])})\n"
            f"  mean dribble duration: {num(s['mean_dribble_steps'])} steps (policy), "
            f"{num(s['mean_opponent_dribble_steps'])} steps ({opponent})\n"
            f"  ends: {ends}")


def _main(args: argparse.Namespace) -> int:
    from soccer_marl.arguments import command_line
    from soccer_marl.bench.common import machine_info
    from soccer_marl.files import write_json_atomic

    env_config = {} if args.max_steps is None else {"max_steps": args.max_steps}
    episodes = evaluate(args.policy, args.opponent, args.episodes, args.seed, args.workers,
                        env_config, progress=not args.no_progress)
    summary = summarize(episodes)
    print(format_summary(args.policy, args.opponent, summary))
    out = args.json or Path(args.out) / f"eval_dribble_{Path(args.policy).stem}.json"
    write_json_atomic(out, {"command": command_line(args), "policy": args.policy,
                            "opponent": args.opponent, "seed": args.seed, "env": env_config,
                            "protocol": "paper: learner attacks +x from the learner's spawn, "
                                        "opponent inside the environment, respawned",
                            "summary": summary,
                            "episodes": [e.__dict__ for e in episodes],
                            "machine": machine_info()})
    print(f"wrote {out}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``eval dribble`` under the ``eval`` command's subparsers."""
    from soccer_marl.arguments import non_negative_int, positive_int

    p = sub.add_parser("dribble", help="a dribble policy against an opponent inside the "
                                       "environment (the paper's protocol): dribble rates, M, "
                                       "durations, ends")
    p.add_argument("policy", help="the learner: a policy name (ppo-dribble, scripted, ...) or a "
                                  "policy file")
    p.add_argument("--opponent", default="scripted",
                   help="the opponent inside the environment (a policy name or file)")
    p.add_argument("--episodes", type=positive_int, default=500, help="episodes")
    p.add_argument("--seed", type=non_negative_int, default=0,
                   help="first seed (then seed + 1, ...)")
    add_run_options(p)
    p.set_defaults(func=_main)


def add_run_options(p: argparse.ArgumentParser) -> None:
    """The options every dribble evaluation takes: processes, the episodes' length, where the
    JSON goes, the progress bar."""
    from soccer_marl.arguments import output_dir, output_file, positive_int

    p.add_argument("--workers", type=positive_int, default=1, help="processes")
    p.add_argument("--max-steps", type=positive_int, default=None,
                   help="policy steps per episode (default: the dribble config's, 3000)")
    p.add_argument("--out", type=output_dir, default="runs/eval",
                   help="the folder the JSON goes to")
    p.add_argument("--json", type=output_file(), help="write the results to this JSON file instead")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


__all__ = ["DribbleEpisode", "evaluate", "format_summary", "summarize"]
