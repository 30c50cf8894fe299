"""Issue #11's comparison: PPO, TRPO, DDPG and SAC on racing and dribbling, the paper's configs
and ours, at the paper's budgets (racing 10^6 steps, dribble 1.7 x 10^6).

Three commands, so that the table grows run by run over many sessions and machines:

* ``run``: trains the grid's runs that are not yet recorded, one after another, each with
  ``soccer-marl train TASK --config configs/train/ALGO-TASK[-paper].yaml --seed S --steps N
  --out runs/algorithms/NAME`` (resuming a folder an interruption left), then records it;
  ``--task``, ``--algo``, ``--variant`` and ``--seeds`` pick a part of the grid, ``--dry-run``
  lists it; ``--jobs N`` trains N runs side by side (one-process configs, such as DDPG's paper
  config, leave the second core idle otherwise), each run's output then in its folder's
  ``train.log``, its record and the table's wall-clock saying how many ran at once;
* ``record DIR...``: evaluates finished run folders (named ``ALGO-TASK[-paper]-seedS``, or
  ``--name``) and writes one file each under ``benchmarks/results/algorithms/``: the run card's
  figures, the training curve (at most 300 points) and the curriculum's changes, and the
  evaluated figures: racing, the mean action over ``--races`` races (speed, lateral offset at the
  finish, finish rate); dribble, a tournament against the scripted dribbler over ``--episodes``
  episodes (M with its 95 % interval); ``--side-by-side N`` says how many runs trained at once
  (``run`` knows it; a folder recorded alone does not say);
* ``search``: the tuning search behind a ``tuned`` config: pilot runs of the task's tuned config
  (``configs/train/ALGO-TASK.yaml``) at ``--steps`` (a part of the budget), one for every
  combination of the ``--set KEY=V1|V2|...`` values (dotted keys into the config, YAML values),
  each evaluated as ``record`` does and ranked by its final training return; written to
  ``benchmarks/results/algorithms/search/ALGO-TASK.json`` (pilots already there are kept, so a
  search grows over sessions too);
* ``report``: reads every recorded run and writes the table
  (``benchmarks/results/algorithms.json`` and ``.md``) and the curves like the paper's Figs. 7,
  8, 12 and 13 (``docs/figures/algorithms_racing.png``, ``algorithms_dribble.png``): return and
  episode length against steps, mean and one standard deviation over seeds, the curriculum's
  changes marked. ``run`` and ``record`` end with it.

The table, per task, algorithm and config: seeds, final training return (the mean of each
seed's last 10 % of iterations; mean over seeds with a 95 % t-interval), steps to the threshold
(racing: a training speed of 0.6 m/s, the paper's figure; dribble: a training success rate of
50 % over the last 100 episodes, all of them against the scripted dribbler), wall-clock and
steps/s from the run cards, and the evaluated figures (racing: speed, offset, finish rate, each
over seeds with its interval; dribble: M of each seed with its Wilson interval, and over all
seeds' games pooled).

Usage::

    python benchmarks/algorithms.py run --task racing --algo trpo --variant paper --seeds 0 1 2
    python benchmarks/algorithms.py run --dry-run
    python benchmarks/algorithms.py record runs/algorithms/ppo-racing-paper-seed0
    python benchmarks/algorithms.py search --task racing --algo trpo --steps 200000 \
        --set "trpo.target_kl=0.01|0.03" --set "actor.hidden_dims=[32, 32]|[64, 64]"
    python benchmarks/algorithms.py report
"""

from __future__ import annotations

import argparse
import functools
import itertools
import json
import math
import re
import subprocess
import sys
import threading
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from soccer_marl import files
from soccer_marl.arguments import positive_int
from soccer_marl.bench import common

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "algorithms"
TABLE = REPO / "benchmarks" / "results" / "algorithms.json"
TABLE_MD = REPO / "benchmarks" / "results" / "algorithms.md"
FIGURES = REPO / "docs" / "figures"
RUNS = Path("runs") / "algorithms"
ALGOS = ("ppo", "trpo", "ddpg", "sac")
TASKS = ("racing", "dribble")
VARIANTS = ("paper", "tuned")
SIDES = ("a", "b")  # a dribble evaluation's sides: the learner, the scripted dribbler
BUDGET = {"racing": 1_000_000, "dribble": 1_700_000}  # the paper's steps per run
CURVE_POINTS = 300
NAME = re.compile(r"^(?P<algo>ppo|trpo|ddpg|sac)-(?P<task>racing|dribble)(?P<paper>-paper)?"
                  r"-seed(?P<seed>\d+)$")
#: Steps to a threshold: the first training row that reaches it.
THRESHOLDS = {"racing": ("speed", 0.6, "training speed >= 0.6 m/s"),
              "dribble": ("success_rate", 0.5, "training success >= 50 % over 100 episodes, all "
                                               "against the scripted dribbler")}
T_95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
        9: 2.262}  # Student's t, two-sided 95 %, by degrees of freedom


@dataclass(frozen=True)
class GridRun:
    """One run of the grid."""

    task: str
    algo: str
    variant: str
    seed: int

    @property
    def name(self) -> str:
        return f"{self.algo}-{self.task}{'-paper' if self.variant == 'paper' else ''}" \
               f"-seed{self.seed}"

    @property
    def config(self) -> str:
        return f"configs/train/{self.name.rsplit('-seed', 1)[0]}.yaml"

    def command(self, run_dir: Path, resume: bool) -> list[str]:
        return train_command(self.task, self.config, self.seed, BUDGET[self.task], run_dir,
                             resume)


def train_command(task: str, config: str | Path, seed: int, steps: int, run_dir: Path,
                  resume: bool) -> list[str]:
    """``soccer-marl train`` of one run into ``run_dir``, or its resumption."""
    if resume:
        return ["soccer-marl", "train", task, "--resume", str(run_dir)]
    return ["soccer-marl", "train", task, "--config", str(config), "--seed", str(seed),
            "--steps", str(steps), "--out", str(run_dir)]


def run_state(run_dir: Path) -> tuple[bool, bool]:
    """(finished, resumable): a run card and an export, or checkpoints without them."""
    finished = (run_dir / "run.yaml").is_file() and (run_dir / "policy.pt").is_file()
    return finished, not finished and run_dir.is_dir() and any(run_dir.glob("model_*"))


def grid() -> list[GridRun]:
    """The issue's grid: racing, every algorithm's paper and tuned configs over 3 seeds (SAC,
    which the paper did not have: tuned only); dribble, PPO and TRPO over 2 seeds and DDPG and
    SAC over 1, tuned configs (the paper's configs of the dribble beside them when asked)."""
    runs = [GridRun("racing", algo, variant, seed) for algo in ALGOS for variant in VARIANTS
            for seed in range(3) if not (algo == "sac" and variant == "paper")]
    runs += [GridRun("dribble", algo, "tuned", seed) for algo in ALGOS
             for seed in range(2 if algo in ("ppo", "trpo") else 1)]
    runs += [GridRun("dribble", algo, "paper", seed) for algo in ("ppo", "trpo", "ddpg")
             for seed in range(2 if algo in ("ppo", "trpo") else 1)]
    return runs


def parse_name(name: str) -> GridRun:
    """A run folder's name as its grid entry; ValueError for a name that is not one."""
    match = NAME.match(name)
    if match is None:
        raise ValueError(f"{name!r} is not a run name ALGO-TASK[-paper]-seedS (ALGO one of "
                         f"{', '.join(ALGOS)}; TASK racing or dribble); say --name")
    return GridRun(match["task"], match["algo"], "paper" if match["paper"] else "tuned",
                   int(match["seed"]))


# -- record ---------------------------------------------------------------------------------
def _thin(rows: Sequence[dict[str, Any]], points: int = CURVE_POINTS) -> list[dict[str, Any]]:
    """At most ``points`` rows, evenly spread, the last kept; only the curve's keys."""
    keys = ("iteration", "steps", "wall_seconds", "mean_return", "mean_length", "success_rate",
            "speed", "curriculum")
    step = max(1, math.ceil(len(rows) / points))
    picked = list(rows[::step])
    if rows and picked[-1] is not rows[-1]:
        picked.append(rows[-1])
    return [{k: r.get(k) for k in keys if k in r} for r in picked]


def threshold_steps(rows: Sequence[dict[str, Any]], task: str) -> int | None:
    """Steps of the first row that reaches the task's threshold, None if none does.

    Dribble: only rows with the scripted dribbler as the opponent (when the rows say which) and
    whose window of episodes (the last :data:`~soccer_marl.training.base.WINDOW`) is all of that
    stage (:func:`scripted_episodes`).
    """
    from soccer_marl.training.base import WINDOW

    key, level, _ = THRESHOLDS[task]
    counts = scripted_episodes(rows) if task == "dribble" else [math.inf] * len(rows)
    for row, count in zip(rows, counts, strict=True):
        value = row.get(key)
        if count >= WINDOW and value is not None and value >= level:
            return int(row["steps"])
    return None


def scripted_episodes(rows: Sequence[dict[str, Any]]) -> list[float]:
    """Per row, the episodes finished against the scripted dribbler since it came in (0 in the
    other stages): the row's ``stage_episodes`` (episodes since the curriculum's last change),
    or for rows written before the trainer kept that count, an estimate, the steps since the
    stage began over the row's mean episode length."""
    counts: list[float] = []
    in_stage, previous_steps, previous_stage = 0.0, 0, None
    for row in rows:
        steps = int(row["steps"])
        stage = (row.get("curriculum") or {}).get("opponent_stage", "scripted")
        if stage != "scripted" or previous_stage not in (None, "scripted"):
            in_stage = 0.0  # another stage, or the change's row: none of the window yet
        elif "stage_episodes" in row:
            in_stage = float(row["stage_episodes"])
        else:
            in_stage += (steps - previous_steps) / max(float(row.get("mean_length") or 1), 1.0)
        previous_steps, previous_stage = steps, stage
        counts.append(in_stage)
    return counts


def final_return(rows: Sequence[dict[str, Any]]) -> float | None:
    """The mean training return of the last 10 % of iterations (at least one)."""
    values = [r["mean_return"] for r in rows if r.get("mean_return") is not None]
    if not values:
        return None
    tail = values[-max(1, len(values) // 10):]
    return sum(tail) / len(tail)


def evaluate_racing(policy: str, races: int, seed: int) -> dict[str, Any]:
    """The mean action over ``races`` races (perception noise on)."""
    from policies import make_policy
    from soccer_marl.evaluation.racing import evaluate, summarize

    runs, _ = evaluate(make_policy(policy, seed=seed, task="racing"), races, seed=seed)
    return summarize(runs)


def evaluate_dribble(policy: str, episodes: int, seed: int, workers: int) -> dict[str, Any]:
    """A tournament against the scripted dribbler (not stored in an episode database)."""
    from league.tournament import TournamentConfig, run

    result = run([policy, "scripted"], TournamentConfig(episodes=episodes, seed=seed,
                                                        workers=workers))
    return {**result.stats.to_dict(), "wall_seconds": result.wall_seconds}


def evaluate(run_dir: Path, task: str, args: argparse.Namespace) -> dict[str, Any]:
    """The evaluated figures of the run's export (racing: ``--races`` races; dribble:
    ``--episodes`` episodes against the scripted dribbler)."""
    policy = str(run_dir / "policy.pt")
    if task == "racing":
        evaluation = evaluate_racing(policy, args.races, args.seed)
        evaluation["finished_share"] = evaluation["finished"] / evaluation["runs"]
        return evaluation
    return evaluate_dribble(policy, args.episodes, args.seed, args.workers)


def record(run_dir: Path, entry: GridRun, args: argparse.Namespace,
           side_by_side: int | None = None) -> Path:
    """Evaluate the finished run in ``run_dir`` and write its record; the record's path.
    ``side_by_side``: how many runs trained at once while this one did (None: not known)."""
    from soccer_marl.training import curves

    card = yaml.safe_load((run_dir / "run.yaml").read_text(encoding="utf-8"))
    if card.get("task") != entry.task:
        raise ValueError(f"{run_dir} trained {card.get('task')!r}, not {entry.task!r}")
    algo = (card.get("config") or {}).get("algo", "ppo")
    if algo != entry.algo:
        raise ValueError(f"{run_dir} trained with {algo!r}, not {entry.algo!r}")
    rows = curves.read_rows(run_dir / curves.PROGRESS)
    print(f"evaluating {entry.name} ({card['steps']:,} steps in {card['wall_clock']})",
          flush=True)
    evaluation = evaluate(run_dir, entry.task, args)
    data = {"name": entry.name, "task": entry.task, "algo": entry.algo,
            "variant": entry.variant, "seed": entry.seed,
            "command": card.get("command"), "config": card.get("config"),
            "git": card.get("git"), "versions": card.get("versions"),
            "steps": card["steps"], "wall_seconds": card["wall_seconds"],
            "steps_per_second": card["steps_per_second"], "resumes": card.get("resumes", 0),
            "side_by_side": side_by_side,
            "final_return": final_return(rows),
            "threshold_steps": threshold_steps(rows, entry.task),
            "curve": _thin(rows), "curriculum_changes": curves.read_rows(
                run_dir / curves.CURRICULUM_LOG),
            "evaluation": evaluation, "evaluated_with": {
                "races": args.races if entry.task == "racing" else None,
                "episodes": args.episodes if entry.task == "dribble" else None,
                "seed": args.seed},
            "machine": common.machine_info()}
    path = args.results / f"{entry.name}.json"
    files.write_json_atomic(path, data)
    print(f"recorded {path}")
    return path


# -- report ---------------------------------------------------------------------------------
def mean_interval(values: Sequence[float | None], low: float | None = None,
                  high: float | None = None) -> dict[str, Any]:
    """Mean, standard deviation and 95 % t-interval of the values that are not None, the
    interval clipped to ``[low, high]``, the range the figure can take (a share in [0, 1], a
    count or a distance >= 0): with 2-3 seeds a t-interval often reaches past it."""
    xs = [float(v) for v in values if v is not None]
    if not xs:
        return {"n": 0, "mean": None, "std": None, "ci_low": None, "ci_high": None}
    mean = sum(xs) / len(xs)
    if len(xs) == 1:
        return {"n": 1, "mean": mean, "std": None, "ci_low": None, "ci_high": None}
    std = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1))
    half = T_95.get(len(xs) - 1, 1.96) * std / math.sqrt(len(xs))
    ci_low, ci_high = mean - half, mean + half
    return {"n": len(xs), "mean": mean, "std": std,
            "ci_low": ci_low if low is None else max(ci_low, low),
            "ci_high": ci_high if high is None else min(ci_high, high)}


def read_records(results: Path) -> list[dict[str, Any]]:
    """Every recorded run, by name."""
    return [json.loads(p.read_text(encoding="utf-8")) for p in sorted(results.glob("*.json"))]


def summarize_group(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One line of the table: the records of one task, algorithm and config."""
    from league.stats import wilson_interval

    task = records[0]["task"]
    reached = [r["threshold_steps"] for r in records if r["threshold_steps"] is not None]
    row: dict[str, Any] = {
        "task": task, "algo": records[0]["algo"], "variant": records[0]["variant"],
        "seeds": sorted(r["seed"] for r in records),
        "steps": mean_interval([r["steps"] for r in records])["mean"],
        "final_return": mean_interval([r["final_return"] for r in records]),
        "threshold": THRESHOLDS[task][2],
        "threshold_reached": f"{len(reached)}/{len(records)}",
        "threshold_steps": mean_interval(reached, low=0.0),
        "wall_minutes": mean_interval([r["wall_seconds"] / 60 for r in records], low=0.0),
        "side_by_side": max((r.get("side_by_side") or 1) for r in records),
        "steps_per_second": mean_interval([r["steps_per_second"] for r in records],
                                          low=0.0)}
    ev = [r["evaluation"] for r in records]
    if task == "racing":
        row.update(speed=mean_interval([e["mean_speed_m_s"] for e in ev], low=0.0),
                   lateral_offset=mean_interval([e["mean_lateral_offset_m"] for e in ev],
                                                low=0.0),
                   finish_rate=mean_interval([e["finished_share"] for e in ev], 0.0, 1.0),
                   races_per_seed=ev[0]["runs"])
    else:
        wins = sum(e["a"]["dribbles"] for e in ev)
        decisive = sum(e["decisive"] for e in ev)
        low_high = wilson_interval(wins, decisive) if decisive else None
        row.update(m_per_seed=[{"seed": r["seed"],
                                **{k: r["evaluation"][k] for k in ("m", "ci_low", "ci_high",
                                                                   "decisive")},
                                "falls": {side: _fall_share(r["evaluation"], side)
                                          for side in SIDES}} for r in records],
                   m_pooled={"m": wins / decisive if decisive else None,
                             "ci_low": low_high[0] if low_high else None,
                             "ci_high": low_high[1] if low_high else None,
                             "decisive": decisive},
                   m=mean_interval([e["m"] for e in ev], 0.0, 1.0),
                   time_out_rate=mean_interval([e["time_out_rate"] for e in ev], 0.0, 1.0),
                   episodes_per_seed=ev[0]["episodes"])
    return row


def _fall_share(evaluation: dict[str, Any], side: str) -> float | None:
    """The share of a dribble evaluation's episodes that ``side`` (a: the learner, b: the
    scripted dribbler) ended by falling; None in records without per-side falls."""
    falls = evaluation.get(side, {}).get("falls")
    return None if falls is None else falls / evaluation["episodes"]


def _fmt(stat: dict[str, Any], digits: int = 2, scale: float = 1.0, unit: str = "") -> str:
    if stat.get("mean") is None:
        return "-"
    text = f"{scale * stat['mean']:,.{digits}f}{unit}"
    if stat.get("ci_low") is not None:
        text += f" [{scale * stat['ci_low']:,.{digits}f}, {scale * stat['ci_high']:,.{digits}f}]"
    return text


def markdown(table: Sequence[dict[str, Any]], command: str) -> str:
    """The table as Markdown, one section per task."""
    lines = ["# The algorithm comparison (issue #11)", "",
             f"Made by `{command}` from the records in `benchmarks/results/algorithms/`. "
             "Figures over seeds: mean [95 % t-interval, clipped to the range the figure can "
             "take]; M per seed: [95 % Wilson interval].",
             ""]
    for task in TASKS:
        rows = [r for r in table if r["task"] == task]
        if not rows:
            continue
        lines += [f"## {task.capitalize()}", "",
                  f"Steps to the threshold: {THRESHOLDS[task][2]}.", ""]
        head = ["algorithm", "config", "seeds", "steps", "final return", "threshold reached",
                "steps to threshold", "wall-clock (min)", "steps/s"]
        head += (["speed (m/s)", "lateral offset (m)", "finish rate"] if task == "racing"
                 else ["M per seed (decisive episodes)", "M pooled", "time-outs",
                       "falls per seed (learner / scripted)"])
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in rows:
            cells = [r["algo"].upper(), r["variant"], str(len(r["seeds"])),
                     f"{r['steps']:,.0f}", _fmt(r["final_return"], 1), r["threshold_reached"],
                     _fmt(r["threshold_steps"], 0), _fmt(r["wall_minutes"], 1) + (
                         f" ({r['side_by_side']} side by side)" if r["side_by_side"] > 1
                         else ""),
                     _fmt(r["steps_per_second"], 0)]
            if task == "racing":
                cells += [_fmt(r["speed"], 3), _fmt(r["lateral_offset"], 3),
                          _fmt(r["finish_rate"], 0, 100, " %")]
            else:
                per_seed = "; ".join(
                    f"{100 * s['m']:.1f} % [{100 * s['ci_low']:.1f}, {100 * s['ci_high']:.1f}]"
                    f" ({s['decisive']})" if s["m"] is not None else "-"
                    for s in r["m_per_seed"])
                pooled = r["m_pooled"]
                cells += [per_seed, "-" if pooled["m"] is None else
                          f"{100 * pooled['m']:.1f} % [{100 * pooled['ci_low']:.1f}, "
                          f"{100 * pooled['ci_high']:.1f}]",
                          _fmt(r["time_out_rate"], 1, 100, " %"),
                          "; ".join(" / ".join("-" if s["falls"][side] is None
                                               else f"{100 * s['falls'][side]:.1f} %"
                                               for side in SIDES)
                                    for s in r["m_per_seed"])]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def report(results: Path, table_path: Path, figures: Path) -> list[dict[str, Any]]:
    """Write the table and the figures from every record under ``results``; the table."""
    from soccer_marl.files import write_text_atomic
    from soccer_marl.training.curves import PANELS, RunCurves, plot_groups

    records = read_records(results)
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    order = {(t, a, v): k for k, (t, a, v) in enumerate(
        (t, a, v) for t in TASKS for a in ALGOS for v in VARIANTS)}
    for r in records:
        groups.setdefault((r["task"], r["algo"], r["variant"]), []).append(r)
    keys = sorted(groups, key=order.__getitem__)
    table = [summarize_group(groups[k]) for k in keys]
    command = "python benchmarks/algorithms.py report"  # what remakes them from the records
    files.write_json_atomic(table_path, {"command": command, "table": table})
    write_text_atomic(table_path.with_suffix(".md"), markdown(table, command))
    print(f"wrote {table_path} and {table_path.with_suffix('.md')}")
    for task, figs in (("racing", "7 and 8"), ("dribble", "12 and 13")):
        curves = {f"{algo.upper()} {variant} ({len(groups[(t, algo, variant)])} seed"
                  f"{'s' if len(groups[(t, algo, variant)]) > 1 else ''})":
                  [RunCurves(r["name"], r["curve"], r["curriculum_changes"])
                   for r in groups[(t, algo, variant)]]
                  for t, algo, variant in keys if t == task}
        if curves:
            path = plot_groups(curves, figures / f"algorithms_{task}.png",
                               f"{task}: PPO, TRPO, DDPG and SAC (mean and one standard "
                               f"deviation over seeds; like the paper's Figs. {figs})", PANELS)
            print(f"wrote {path}")
    return table


# -- run --------------------------------------------------------------------------------------
def plan(args: argparse.Namespace) -> list[GridRun]:
    """The grid's runs the options pick that are not recorded yet."""
    picked = [r for r in grid() if (not args.task or r.task in args.task)
              and (not args.algo or r.algo in args.algo)
              and (not args.variant or r.variant in args.variant)
              and (args.seeds is None or r.seed in args.seeds)]
    return [r for r in picked if not (args.results / f"{r.name}.json").is_file()]


def run_grid(args: argparse.Namespace) -> int:
    """Train and record each planned run: one after another, or ``--jobs`` side by side (each
    recorded as soon as it ends, while the others train on)."""
    todo = plan(args)
    if not todo:
        print("nothing to do: every picked run is recorded")
        return 0
    work = []
    for entry in todo:
        run_dir = args.runs / entry.name
        finished, resume = run_state(run_dir)
        command = entry.command(run_dir, resume)
        print(("(finished) " if finished else "") + " ".join(command), flush=True)
        work.append((entry, run_dir, None if finished else command))
    if args.dry_run:
        return 0
    lock = threading.Lock()  # one record and one report at a time
    run_side_by_side(args.jobs, [functools.partial(_train_and_record, entry, run_dir, command,
                                                   args, lock)
                                 for entry, run_dir, command in work])
    return 0


def train(command: list[str], run_dir: Path, name: str, jobs: int) -> None:
    """Run one training ``command``: its output on this console when it runs alone (``jobs``
    1), else in ``train.log`` in its folder."""
    if jobs == 1:
        subprocess.run(command, check=True)
        return
    run_dir.mkdir(parents=True, exist_ok=True)
    log = run_dir / "train.log"
    print(f"{name}: training, its output in {log}", flush=True)
    with log.open("a", encoding="utf-8") as out:
        subprocess.run(command, check=True, stdout=out, stderr=subprocess.STDOUT)


def run_side_by_side(jobs: int, tasks: Sequence[Any]) -> None:
    """Call every task (a function of no arguments), ``jobs`` at a time; an error stops the
    rest from starting once the tasks going on have finished."""
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(task) for task in tasks]
        try:
            for future in as_completed(futures):
                future.result()
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)  # the runs going on finish
            raise


def _train_and_record(entry: GridRun, run_dir: Path, command: list[str] | None,
                      args: argparse.Namespace, lock: threading.Lock) -> None:
    """Train one run (None: it is finished), then record it and rewrite the table. With
    ``--jobs`` above 1 the training's output goes to ``train.log`` in its folder."""
    if command is not None:
        train(command, run_dir, entry.name, args.jobs)
    with lock:
        record(run_dir, entry, args, side_by_side=args.jobs if command is not None else None)
        report(args.results, args.table, args.figures)


# -- search -----------------------------------------------------------------------------------
def parse_settings(items: Sequence[str]) -> dict[str, list[Any]]:
    """``KEY=V1|V2`` options as ``{KEY: [V1, V2]}`` (values parsed as YAML)."""
    settings: dict[str, list[Any]] = {}
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or not key or not values:
            raise ValueError(f"--set {item!r}: want KEY=V1|V2|... (a dotted key into the config)")
        settings[key.strip()] = [yaml.safe_load(v) for v in values.split("|")]
    return settings


def with_setting(config: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    """A copy of ``config`` with the dotted ``key`` set to ``value`` (blocks made as needed)."""
    out = json.loads(json.dumps(config))
    node = out
    *parents, last = key.split(".")
    for part in parents:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ValueError(f"--set {key}: {part!r} is not a block of the config")
    node[last] = value
    return out


def search(args: argparse.Namespace) -> int:
    """Train, evaluate and rank one pilot per combination of the settings (``--jobs`` side by
    side, each recorded as soon as it ends)."""
    from soccer_marl.config import read_yaml
    from soccer_marl.files import write_text_atomic
    from soccer_marl.training.config import load_config

    base_path = REPO / f"configs/train/{args.algo}-{args.task}.yaml"
    base = read_yaml(base_path)
    settings = parse_settings(args.set)
    out = args.results / "search" / f"{args.algo}-{args.task}.json"
    done = json.loads(out.read_text(encoding="utf-8")) if out.is_file() else {"pilots": []}
    pilots: list[dict[str, Any]] = done["pilots"]
    combos = [dict(zip(settings, values, strict=True))
              for values in itertools.product(*settings.values())]
    names = {p["name"] for p in pilots}
    work = []
    for combo in combos:
        key = json.dumps({"steps": args.steps, "seed": args.train_seed, **combo}, sort_keys=True)
        if any(p["key"] == key for p in pilots):
            print(f"(recorded) {combo}")
            continue
        config = base
        for k, v in combo.items():
            config = with_setting(config, k, v)
        number = len(pilots) + len(work)
        while f"{args.algo}-{args.task}-p{number}" in names:
            number += 1
        name = f"{args.algo}-{args.task}-p{number}"
        names.add(name)
        run_dir = args.runs / "search" / name
        config_path = args.runs / "search" / f"{name}.yaml"
        config_path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(config_path, yaml.safe_dump(config, sort_keys=False))
        load_config(config_path)  # a bad key or value fails here, before any training
        finished, resume = run_state(run_dir)
        command = [] if finished else train_command(args.task, config_path, args.train_seed,
                                                    args.steps, run_dir, resume)
        print(f"{name}: {combo}: {' '.join(command) or '(trained)'}", flush=True)
        work.append({"key": key, "name": name, "settings": combo, "run_dir": run_dir,
                     "command": command})
    if not args.dry_run:
        lock = threading.Lock()  # one record at a time
        searched = {"task": args.task, "algo": args.algo,
                    "base_config": str(base_path.relative_to(REPO)), "base": base,
                    "ranked_by": "final training return (the mean of the last 10 % of "
                                 "iterations)", "pilots": pilots}
        run_side_by_side(args.jobs, [functools.partial(_pilot, pilot, args, searched, out, lock)
                                     for pilot in work])
    for rank, p in enumerate(pilots, 1):
        print(f"{rank}. {p['name']} {p['settings']}: final return {p['final_return']:.2f}"
              if p["final_return"] is not None else f"{rank}. {p['name']}: no return")
    return 0


def _pilot(pilot: dict[str, Any], args: argparse.Namespace, searched: dict[str, Any], out: Path,
           lock: threading.Lock) -> None:
    """Train one pilot (unless finished), evaluate it, and add it to the search's record."""
    from soccer_marl.training import curves

    run_dir = pilot["run_dir"]
    if pilot["command"]:
        train(pilot["command"], run_dir, pilot["name"], args.jobs)
    card = yaml.safe_load((run_dir / "run.yaml").read_text(encoding="utf-8"))
    rows = curves.read_rows(run_dir / curves.PROGRESS)
    with lock:
        entry = {"key": pilot["key"], "name": pilot["name"], "settings": pilot["settings"],
                 "steps": card["steps"], "wall_seconds": card["wall_seconds"],
                 "side_by_side": args.jobs if pilot["command"] else None,
                 "final_return": final_return(rows),
                 "threshold_steps": threshold_steps(rows, args.task),
                 "evaluation": evaluate(run_dir, args.task, args)}
        pilots = searched["pilots"]
        pilots.append(entry)
        pilots.sort(key=lambda p: -(p["final_return"] if p["final_return"] is not None
                                    else -math.inf))
        files.write_json_atomic(out, {**searched, "machine": common.machine_info()})
        print(f"recorded {pilot['name']} in {out}", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--results", type=Path, default=RESULTS,
                        help="where the per-run records go")
    parser.add_argument("--table", type=Path, default=TABLE,
                        help="the table (JSON; the Markdown beside it)")
    parser.add_argument("--figures", type=Path, default=FIGURES, help="where the curves go")
    sub = parser.add_subparsers(dest="cmd", required=True)
    evaluation = argparse.ArgumentParser(add_help=False)
    evaluation.add_argument("--races", type=int, default=20, help="races per racing run")
    evaluation.add_argument("--episodes", type=int, default=500,
                            help="episodes per dribble run against the scripted dribbler")
    evaluation.add_argument("--seed", type=int, default=0, help="evaluation seed")
    evaluation.add_argument("--workers", type=int, default=2, help="tournament processes")
    r = sub.add_parser("run", parents=[evaluation], help="train and record the grid's "
                                                         "runs not yet recorded")
    r.add_argument("--task", nargs="+", choices=TASKS)
    r.add_argument("--algo", nargs="+", choices=ALGOS)
    r.add_argument("--variant", nargs="+", choices=VARIANTS)
    r.add_argument("--seeds", nargs="+", type=int)
    r.add_argument("--runs", type=Path, default=RUNS, help="where the run folders go")
    r.add_argument("--jobs", type=positive_int, default=1,
                   help="runs trained side by side (for one-process configs such as DDPG's "
                        "paper config on 2 cores; each record says so)")
    r.add_argument("--dry-run", action="store_true", help="list the runs and stop")
    c = sub.add_parser("record", parents=[evaluation], help="evaluate and record finished "
                                                            "run folders")
    c.add_argument("run_dirs", nargs="+", type=Path)
    c.add_argument("--name", help="the grid name ALGO-TASK[-paper]-seedS (one folder only; "
                                  "default: the folder's name)")
    c.add_argument("--side-by-side", type=positive_int,
                   help="how many runs trained at once while these did (default: not known)")
    h = sub.add_parser("search", parents=[evaluation], help="pilot runs over settings of a "
                                                            "tuned config, ranked")
    h.add_argument("--task", choices=TASKS, required=True)
    h.add_argument("--algo", choices=ALGOS, required=True)
    h.add_argument("--steps", type=int, required=True, help="steps per pilot")
    h.add_argument("--set", action="append", default=[], metavar="KEY=V1|V2",
                   help="a dotted config key and the values to try (repeatable)")
    h.add_argument("--train-seed", type=int, default=0, help="the pilots' training seed")
    h.add_argument("--runs", type=Path, default=RUNS, help="where the run folders go")
    h.add_argument("--jobs", type=positive_int, default=1,
                   help="pilots trained side by side (one-process configs on 2 cores)")
    h.add_argument("--dry-run", action="store_true", help="list the pilots and stop")
    sub.add_parser("report", help="the table and the figures from the records")
    args = parser.parse_args(argv)
    files.check_output_dir(args.results)
    files.check_output_file(args.table, (".json",))
    if args.cmd == "run":
        return run_grid(args)
    if args.cmd == "search":
        try:
            parse_settings(args.set)
        except ValueError as exc:
            parser.error(str(exc))
        if not args.set:
            parser.error("search needs at least one --set KEY=V1|V2")
        try:
            return search(args)
        except ValueError as exc:  # a bad key or value (ConfigError is a ValueError)
            parser.error(str(exc))
    if args.cmd == "record":
        if args.name and len(args.run_dirs) > 1:
            parser.error("--name names one run folder")
        common.check_finished_runs(parser, args.run_dirs)
        try:
            entries = [parse_name(args.name or d.name) for d in args.run_dirs]
        except ValueError as exc:
            parser.error(str(exc))
        for run_dir, entry in zip(args.run_dirs, entries, strict=True):
            record(run_dir, entry, args, side_by_side=args.side_by_side)
    if not read_records(args.results):
        parser.error(f"no recorded runs in {args.results}")
    report(args.results, args.table, args.figures)
    return 0


if __name__ == "__main__":
    sys.exit(main())
