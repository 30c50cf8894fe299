"""Kick benchmark (``soccer-marl bench kick``): many kicks from where the approach leaves the
ball, perception noise on.

Each trial is one game episode on RoboCup's field (``pitch: robocup``, room for any kick): the
ball at rest near (-8, 0), the kicker 1-1.5 m from it facing anywhere, a frozen opponent far
off. The scripted player (:class:`policies.game_player.ScriptedPlayer`, its kick range
unbounded) approaches the ball and kicks as soon as it is lined up toward the goal at +x;
from the kick's command on, the robot stands and the ball rolls to rest. Per trial: the
distance the ball went (from the command to rest), its direction's error from the robot's
heading at the command (the kick's aim), the approach's and the kick's seconds (command to
standing again), and whether the robot fell; trials whose approach never lines up within
``approach_seconds`` are counted apart. Trials run in parallel processes, seeded.
"""

from __future__ import annotations

import argparse
import math
import statistics
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from soccer_marl.walking.kick import KickParams
from soccer_marl.workers import WorkerPool

#: The kick's aims (issue 36): median distance, median direction error, fall share.
AIMS = {"median_distance_m": 6.0, "median_direction_error_deg": 10.0, "fall_rate": 0.02}


@dataclass(frozen=True)
class KickBenchConfig:
    """Sizes of the benchmark."""

    kicks: int = 200
    approach_seconds: float = 30.0  # the approach's limit
    roll_seconds: float = 15.0  # the longest the ball is watched after the command
    workers: int = 2
    seed: int = 0


class _KickOnce:
    """The scripted player until its first kick, then standing; it stands on the episode's
    first step too, whose observation is from before the trial's scene was arranged."""

    def __init__(self, player: Any) -> None:
        self.player = player
        self.steps = 0
        self.kicked_at: int | None = None  # the step of the kick's command

    def reset(self) -> None:
        self.player.reset()
        self.steps, self.kicked_at = 0, None

    def act(self, observation: np.ndarray) -> np.ndarray:
        self.steps += 1
        if self.steps == 1 or self.kicked_at is not None:
            return np.zeros(5, dtype=np.float32)
        action = self.player.act(observation)
        if action[3] > 0:
            self.kicked_at = self.steps
        return action


def trial(seed: int, config: KickBenchConfig = KickBenchConfig(),
          params: KickParams | None = None) -> dict[str, Any]:
    """One kick (see the module's docstring), with ``params`` (None: the game's kick)."""
    import soccer_marl
    from policies.game_player import PlayerConfig, ScriptedPlayer
    from soccer_marl.envs.infos import outcome_name
    from soccer_marl.rollout import play

    rng = np.random.default_rng(seed)
    step = 0.1  # s: the game's policy step
    approach, roll = round(config.approach_seconds / step), round(config.roll_seconds / step)
    env = soccer_marl.parallel_env(task="game", pitch="robocup", opponent="frozen",
                                   max_steps=approach + roll + 1)
    task = env.task
    if params is not None:
        task.walkers[0].engine.kick_params = params
    kicker = _KickOnce(ScriptedPlayer(PlayerConfig(kick_range=1e6), pitch="robocup"))
    seen: dict[str, Any] = {}

    def arrange(_observations: Any, _infos: Any) -> None:
        ball = (-8.0 + rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5))
        r, a = rng.uniform(1.0, 1.5), rng.uniform(-math.pi, math.pi)
        pose = (ball[0] + r * math.cos(a), ball[1] + r * math.sin(a),
                rng.uniform(-math.pi, math.pi))
        task.arrange([pose, (10.0, 8.0, math.pi)], ball)

    def watch(_step: Any) -> None:
        if kicker.kicked_at == kicker.steps and "start" not in seen:
            seen["start"] = (task.state()[-2:].copy(), task.trackers[0].yaw, kicker.steps)
        elif ("start" in seen and "kick_steps" not in seen
              and not task.walkers[0].engine.kicking):
            seen["kick_steps"] = kicker.steps - seen["start"][2]

    episode = play(env, {"blue": kicker}, seed=seed, on_reset=arrange, on_step=watch,
                   max_steps=approach + roll)
    fell = outcome_name(episode.infos["blue"]) == "fell"
    result: dict[str, Any] = {"seed": seed, "lined_up": False, "fell": fell}
    if "start" in seen and seen["start"][2] <= approach:
        b0, yaw, at = seen["start"]
        d = task.state()[-2:] - b0
        distance = float(np.hypot(*d))
        error = math.remainder(math.atan2(d[1], d[0]) - yaw, math.tau)
        result.update(lined_up=True, approach_seconds=(at - 1) * step, distance_m=distance,
                      direction_error_deg=abs(math.degrees(error)) if distance > 0.05 else 180.0,
                      kick_seconds=seen["kick_steps"] * step if "kick_steps" in seen else None)
    env.close()
    return result


def _worker(args: tuple[int, KickBenchConfig, KickParams | None]) -> dict[str, Any]:
    return trial(*args)


def run(config: KickBenchConfig = KickBenchConfig(),
        progress: Callable[[], Any] | None = None,
        params: KickParams | None = None) -> dict[str, Any]:
    """Every trial with the kick ``params`` (None: the game's), then the summary (medians over
    the kicks made; falls over all trials)."""
    jobs = [(config.seed + i, config, params) for i in range(config.kicks)]
    trials = []
    with WorkerPool(config.workers) as pool:
        for result in (pool.map(_worker, jobs) if config.workers > 1 else map(_worker, jobs)):
            trials.append(result)
            if progress is not None:
                progress()
    kicked = [t for t in trials if t["lined_up"]]
    summary: dict[str, Any] = {
        "kicks": len(kicked), "trials": len(trials),
        "approach_failures": sum(not t["lined_up"] for t in trials),
        "fall_rate": sum(t["fell"] for t in trials) / len(trials),
    }
    if kicked:
        for key in ("distance_m", "direction_error_deg", "approach_seconds"):
            values = [t[key] for t in kicked]
            summary[f"median_{key}"] = statistics.median(values)
        summary["distance_m_quartiles"] = statistics.quantiles(
            [t["distance_m"] for t in kicked], n=4) if len(kicked) > 1 else None
        times = [t["kick_seconds"] for t in kicked if t["kick_seconds"] is not None]
        summary["median_kick_seconds"] = statistics.median(times) if times else None
    summary["aims"] = {name: _met(name, summary.get(name), bound)
                       for name, bound in AIMS.items()}
    return {"config": config.__dict__, "summary": summary, "trials": trials}


def _met(name: str, value: float | None, bound: float) -> dict[str, Any]:
    if value is None:
        return {"value": None, "bound": bound, "met": False}
    met = value >= bound if name == "median_distance_m" else value <= bound
    return {"value": value, "bound": bound, "met": bool(met)}


def _command(args: argparse.Namespace) -> int:
    from soccer_marl import console
    from soccer_marl.bench import common
    from soccer_marl.walking.kick import load_kick_params

    config = KickBenchConfig(kicks=args.kicks, workers=args.workers, seed=args.seed)
    params = load_kick_params(args.kick)
    print(f"kick benchmark: {config.kicks} kicks of {args.kick} from where the approach leaves "
          f"the ball, perception noise on")
    with console.progress_bar(config.kicks, "kicks", "kick", not args.no_progress) as bar:
        result = run(config, progress=bar.update, params=params)
    result["kick"] = {"file": args.kick, **params.__dict__}
    s = result["summary"]
    print(f"kicks made: {s['kicks']} of {s['trials']} (approach never lined up: "
          f"{s['approach_failures']}); falls: {s['fall_rate']:.1%}")
    if s["kicks"]:
        print(f"median distance {s['median_distance_m']:.2f} m, median direction error "
              f"{s['median_direction_error_deg']:.1f} deg, median approach "
              f"{s['median_approach_seconds']:.1f} s, median kick "
              f"{s['median_kick_seconds'] or float('nan'):.1f} s")
    for name, aim in s["aims"].items():
        print(f"  {name}: {aim['value']} against {aim['bound']}: "
              f"{'met' if aim['met'] else 'NOT met'}")
    return common.record(result, args)


def add_parser(bsub: argparse._SubParsersAction) -> None:
    """Add ``bench kick`` to the ``bench`` command group."""
    from soccer_marl.arguments import non_negative_int, positive_int
    from soccer_marl.bench import common

    p = bsub.add_parser("kick", help="distance, direction error, time and falls of many kicks "
                                     "from where the approach leaves the ball")
    p.add_argument("--kicks", type=positive_int, default=KickBenchConfig.kicks,
                   help="kicks (trials)")
    p.add_argument("--workers", type=positive_int, default=KickBenchConfig.workers,
                   help="processes")
    p.add_argument("--seed", type=non_negative_int, default=0, help="the first trial's seed")
    p.add_argument("--kick", default="kick/default.yaml",
                   help="the kick's parameters: YAML, a path or relative to configs/ (default: "
                        "the shipped kick; soccer-marl walk tune-kick writes tuned ones)")
    common.record_options(p)
    p.set_defaults(func=_command)
