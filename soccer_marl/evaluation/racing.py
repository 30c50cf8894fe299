"""``soccer-marl eval racing POLICY``: a racing policy against the GoStraight baseline.

Runs ``--runs`` racing episodes of POLICY and as many of GoStraight (the paper's open-loop
baseline, a constant forward request) on the same seeds (``seed``, ``seed + 1``, ...; the seed
drives the walking engine's perception noise), both acting deterministically (a learned
policy's mean action). It prints a table, writes the figures to JSON and the trajectories to a
PNG like the paper's Fig. 9.

Definitions (positions are the torso's, in the track frame of the racing observation):

* finished: the run ended by crossing the finish line, x >= 18 m;
* finish time: from the first observation (after the settle cycles) to the crossing of
  x = 18 m, interpolated linearly between the two policy steps around it;
* speed of a finished run: (18 m - x at the first observation) / finish time; *mean speed*:
  its mean over the finished runs;
* lateral offset at the finish: |y| at the crossing (interpolated); its mean over the finished
  runs;
* falls, left track, time limit: how many runs ended that way (the episode's outcome).
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from soccer_marl.console import counted
from soccer_marl.envs.infos import outcome_name
from soccer_marl.skills import is_normalized
from soccer_marl.tasks.observations import RACING
from soccer_marl.world.field import RACING_TRACK

FINISH_X_M = RACING_TRACK.x_max - RACING_TRACK.x_min  # the finish line, from the start line
OUTCOMES = ("finished", "fell", "left_track", "time_limit")
POLICY_COLOUR, BASELINE_COLOUR = "tab:blue", "tab:orange"
_X, _Y = RACING.index("x"), RACING.index("y")


def finish_crossing(xs: Sequence[float], ys: Sequence[float], step_seconds: float,
                    finish_x: float = FINISH_X_M) -> tuple[float, float] | None:
    """(time, y) where the path first reaches ``finish_x``, interpolated between the policy
    steps around it (time 0 at the first point); None when it never does."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    reached = np.flatnonzero(xs >= finish_x)
    if len(reached) == 0:
        return None
    k = int(reached[0])
    if k == 0:
        return 0.0, float(ys[0])
    f = (finish_x - xs[k - 1]) / (xs[k] - xs[k - 1])
    return (k - 1 + f) * step_seconds, float(ys[k - 1] + f * (ys[k] - ys[k - 1]))


@dataclass(frozen=True)
class RaceRun:
    """One racing episode: its seed, outcome and torso path, one point per observation."""

    seed: int
    outcome: str
    xs: np.ndarray
    ys: np.ndarray
    step_seconds: float

    @property
    def crossing(self) -> tuple[float, float] | None:
        """(finish time s, y m) of a finished run, else None."""
        if self.outcome != "finished":
            return None
        return finish_crossing(self.xs, self.ys, self.step_seconds)

    @property
    def speed(self) -> float | None:
        """Distance to the finish line over the finish time (m/s), finished runs only."""
        c = self.crossing
        return None if c is None or c[0] <= 0 else (FINISH_X_M - float(self.xs[0])) / c[0]

    @property
    def lateral_offset(self) -> float | None:
        """|y| at the finish line (m), finished runs only."""
        c = self.crossing
        return None if c is None else abs(c[1])

    def record(self) -> dict[str, Any]:
        """This run for the JSON results."""
        c = self.crossing
        return {"seed": self.seed, "outcome": self.outcome,
                "seconds": round((len(self.xs) - 1) * self.step_seconds, 3),
                "finish_time_s": None if c is None else round(c[0], 3),
                "speed_m_s": _round(self.speed), "lateral_offset_m": _round(self.lateral_offset),
                "final_x_m": round(float(self.xs[-1]), 3),
                "final_y_m": round(float(self.ys[-1]), 3)}


def _round(value: float | None, digits: int = 4) -> float | None:
    return None if value is None else round(float(value), digits)


def _mean(values: Sequence[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return float(np.mean(kept)) if kept else None


def summarize(runs: Sequence[RaceRun]) -> dict[str, Any]:
    """The figures of a set of runs (see the module's definitions)."""
    counts = {o: sum(r.outcome == o for r in runs) for o in OUTCOMES}
    speeds = [r.speed for r in runs if r.speed is not None]
    return {"runs": len(runs), "finished": counts["finished"],
            "finish_rate": counts["finished"] / len(runs) if runs else None,
            "mean_speed_m_s": _round(_mean(speeds)),
            "std_speed_m_s": _round(float(np.std(speeds))) if speeds else None,
            "mean_lateral_offset_m": _round(_mean([r.lateral_offset for r in runs])),
            "max_lateral_offset_m": _round(max((r.lateral_offset for r in runs
                                                if r.lateral_offset is not None),
                                               default=None)),
            "falls": counts["fell"], "left_track": counts["left_track"],
            "time_limit": counts["time_limit"]}


def race(env: Any, policy: Any, seed: int) -> RaceRun:
    """One episode of ``policy`` in the racing environment ``env``, reset with ``seed``."""
    from soccer_marl.rollout import play

    (agent,) = env.possible_agents
    path: list[np.ndarray] = []
    episode = play(env, {agent: policy}, seed=seed,
                   on_reset=lambda obs, _: path.append(obs[agent][[_X, _Y]]),
                   on_step=lambda step: path.append(step.observations[agent][[_X, _Y]]))
    xy = np.asarray(path, dtype=np.float64)
    return RaceRun(seed, outcome_name(episode.infos[agent]), xy[:, 0], xy[:, 1],
                   env.config.step_seconds)


def evaluate(policy: Any, runs: int, seed: int = 0, max_steps: int | None = None,
             progress: Callable[[], None] | None = None) -> tuple[list[RaceRun], dict[str, Any]]:
    """``runs`` episodes of ``policy`` on seeds ``seed ...``; the runs and the settings."""
    from soccer_marl.envs.parallel_env import SoccerEnv

    config: dict[str, Any] = {"normalized_actions": is_normalized(policy)}
    if max_steps is not None:
        config["max_steps"] = max_steps
    env = SoccerEnv("racing", **config)
    try:
        results = []
        for i in range(runs):
            results.append(race(env, policy, seed + i))
            if progress is not None:
                progress()
    finally:
        env.close()
    c = env.config
    settings = {"action_repeat": c.action_repeat, "step_seconds": c.step_seconds,
                "max_steps": c.max_steps, "perception_noise": c.perception_noise,
                "normalized_actions": c.normalized_actions, "finish_x_m": FINISH_X_M,
                "track_half_width_m": RACING_TRACK.y_max}
    return results, settings


DEFINITIONS = {
    "finish_time_s": "first observation to the crossing of x = 18 m, interpolated between steps",
    "speed_m_s": "(18 m - x at the first observation) / finish time, finished runs",
    "mean_speed_m_s": "mean speed over the finished runs",
    "lateral_offset_m": "|y| at the crossing of the finish line (interpolated), finished runs",
    "falls / left_track / time_limit": "number of runs that ended so",
}


@dataclass(frozen=True)
class RacingComparison:
    """POLICY's runs and the baseline's on the same seeds, with what was run."""

    policy_label: str
    baseline_label: str
    policy_runs: list[RaceRun]
    baseline_runs: list[RaceRun]
    settings: dict[str, Any]
    policy_info: dict[str, Any]
    seed: int
    #: POLICY is the baseline itself (GoStraight at the baseline's speed): raced once
    is_baseline: bool = False

    @property
    def actions(self) -> str:
        """"deterministic" or "sampled": how POLICY chose its actions."""
        return "deterministic" if self.policy_info.get("deterministic", True) else "sampled"

    def to_dict(self) -> dict[str, Any]:
        """The results as JSON-ready data (definitions in the module doc)."""
        n = len(self.policy_runs)
        return {"task": "racing", "runs": n, "seeds": [self.seed, self.seed + n - 1],
                "deterministic": self.policy_info.get("deterministic", True),
                "env": self.settings,
                "definitions": DEFINITIONS,
                "policy": {"label": self.policy_label, **self.policy_info,
                           "summary": summarize(self.policy_runs),
                           "runs": [r.record() for r in self.policy_runs]},
                "baseline": {"label": self.baseline_label,
                             "summary": summarize(self.baseline_runs),
                             "runs": [r.record() for r in self.baseline_runs]}}

    def plot(self, path: str | Path) -> Path:
        """The trajectories figure (Fig. 9) as a PNG."""
        from soccer_marl.evaluation.plot import RaceGroup, plot_races

        def paths(runs: list[RaceRun]) -> list[tuple[np.ndarray, np.ndarray, str]]:
            return [(r.xs, r.ys, r.outcome) for r in runs]

        n = len(self.policy_runs)
        seeds = f"seed {self.seed}" if n == 1 else f"seeds {self.seed}-{self.seed + n - 1}"
        groups = [RaceGroup(self.baseline_label, paths(self.baseline_runs), BASELINE_COLOUR,
                            "--", 2.4),
                  RaceGroup(self.policy_label, paths(self.policy_runs), POLICY_COLOUR)]
        title = (f"Racing: {self.policy_label} against {self.baseline_label}, "
                 f"{counted(n, 'run')} each ({seeds}, {self.actions} actions)")
        return plot_races(path, groups, title)

    def table(self) -> str:
        """The figures side by side, as printed by the command."""
        p, b = summarize(self.policy_runs), summarize(self.baseline_runs)

        def num(value: float | None, unit: str, digits: int = 3) -> str:
            return "-" if value is None else f"{value:.{digits}f} {unit}"

        rows = [("finished", f"{p['finished']}/{p['runs']}", f"{b['finished']}/{b['runs']}"),
                ("mean speed", num(p["mean_speed_m_s"], "m/s"), num(b["mean_speed_m_s"], "m/s")),
                ("mean |y| at the finish", num(p["mean_lateral_offset_m"], "m"),
                 num(b["mean_lateral_offset_m"], "m")),
                ("falls", str(p["falls"]), str(b["falls"])),
                ("left the track", str(p["left_track"]), str(b["left_track"])),
                ("time limit", str(p["time_limit"]), str(b["time_limit"]))]
        header = ("", self.policy_label, f"{self.baseline_label} (baseline)")
        if self.is_baseline:  # one column: the policy is the baseline
            header = ("", f"{self.policy_label} (the baseline, {self.baseline_label})")
            rows = [r[:2] for r in rows]
        widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
        return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
                         for r in [header, *rows])


def compare(spec: Any, runs: int = 20, seed: int = 0, baseline_speed: float | None = None,
            max_steps: int | None = None, show_progress: bool = True) -> RacingComparison:
    """Race ``spec`` (a policy name, file or object) and GoStraight on the same seeds."""
    from policies import GoStraight, RandomActions, is_policy_path, make_policy
    from soccer_marl.console import progress_bar

    if runs < 1:
        raise ValueError(f"runs must be at least 1, got {runs}")
    policy = make_policy(spec, seed=seed, task="racing")
    baseline = GoStraight() if baseline_speed is None else GoStraight(baseline_speed)
    label = Path(spec).name if is_policy_path(spec) else str(spec)
    info = {"spec": str(spec), "class": type(policy).__name__,
            "normalized": is_normalized(policy),
            "deterministic": not isinstance(policy, RandomActions)
            and bool(getattr(policy, "deterministic", True))}
    if getattr(policy, "format", None):
        info["format"] = policy.format
    # GoStraight at the baseline's speed is the baseline: the same runs, raced once
    same = type(policy) is GoStraight and policy.speed == baseline.speed
    with progress_bar(runs if same else 2 * runs, "racing", "run", show_progress) as bar:
        bar.set_postfix_str(label)
        policy_runs, settings = evaluate(policy, runs, seed, max_steps, bar.update)
        baseline_runs = policy_runs
        if not same:
            bar.set_postfix_str("baseline")
            baseline_runs, _ = evaluate(baseline, runs, seed, max_steps, bar.update)
    return RacingComparison(label, f"GoStraight {baseline.speed:g} m/s", policy_runs,
                            baseline_runs, settings, info, seed, is_baseline=same)


def output_name(spec: Any) -> str:
    """A file-name stem for a policy spec: ``go-straight`` -> ``racing_go_straight``."""
    from policies import is_policy_path

    stem = Path(spec).stem if is_policy_path(spec) else str(spec)
    return "racing_" + (re.sub(r"[^A-Za-z0-9]+", "_", stem).strip("_") or "policy")


def _main(args: argparse.Namespace) -> int:
    from soccer_marl import files
    from soccer_marl.arguments import command_line
    from soccer_marl.bench import common

    out_dir = Path(args.out)
    # both outputs are checked before the runs, so that a bad path loses no results
    json_path = files.check_output_file(args.json or out_dir / f"{output_name(args.policy)}.json")
    plot_path = files.check_output_file(args.plot or out_dir / f"{output_name(args.policy)}.png",
                                         (".png",))
    result = compare(args.policy, args.runs, args.seed, args.baseline_speed, args.max_steps,
                     show_progress=not args.no_progress)
    seeds = (f"seed {args.seed}" if args.runs == 1 else
             f"seeds {args.seed}-{args.seed + args.runs - 1}")
    print(f"racing, {counted(args.runs, 'run')} each on {seeds}, {result.actions} actions:")
    print(result.table())
    result.plot(plot_path)
    data = {"command": command_line(args),
            **result.to_dict(), "plot": str(plot_path), "machine": common.machine_info()}
    files.write_json_atomic(json_path, data)
    print(f"wrote {json_path} and {plot_path}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``eval racing`` under the ``eval`` command's subparsers."""
    from soccer_marl.arguments import (
        non_negative_int,
        output_dir,
        output_file,
        positive_float,
        positive_int,
    )

    p = sub.add_parser("racing", help="a racing policy against GoStraight: speed, lateral "
                                      "offset, finish rate, falls, trajectory plot")
    p.add_argument("policy", help="a policy name (go-straight, go-straight=0.7, ...), "
                                  "package.module:factory or a policy file (rsl-rl "
                                  "checkpoint, TorchScript, ONNX)")
    p.add_argument("--runs", type=positive_int, default=20, help="episodes per policy")
    p.add_argument("--seed", type=non_negative_int, default=0,
                   help="first seed (then seed + 1, ...)")
    p.add_argument("--baseline-speed", type=positive_float, default=None,
                   help="GoStraight's forward request in m/s (default: its own, 0.5)")
    p.add_argument("--max-steps", type=positive_int, default=None,
                   help="policy steps per episode (default: the racing config's)")
    p.add_argument("--out", type=output_dir, default="runs/eval",
                   help="the folder the JSON and PNG go to")
    p.add_argument("--json", type=output_file(), help="write the results to this JSON file instead")
    p.add_argument("--plot", type=output_file(".png"),
                   help="write the trajectories figure here instead (PNG)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_main)
