"""``soccer-marl train racing|dribble [--algo ppo|trpo|ddpg|sac]`` and
``soccer-marl plot DIR...``."""

from __future__ import annotations

import argparse
from pathlib import Path


def _train(args: argparse.Namespace) -> int:
    from soccer_marl.arguments import command_line
    from soccer_marl.training.trainer import plan_run, train

    overrides = {key: value for key, value in (
        ("seed", args.seed), ("workers", args.workers), ("num_envs", args.envs),
        ("total_steps", args.steps), ("max_minutes", args.max_minutes)) if value is not None}
    config, run_dir, resume = plan_run(args.task, args.config, overrides, args.out, args.resume,
                                       args.algo)
    train(config, run_dir, resume=resume, command=command_line(args),
          progress=not args.no_progress)
    return 0


def _plot(args: argparse.Namespace) -> int:
    from soccer_marl.training.curves import plot

    out = args.out or Path(args.dirs[0]) / "curves.png"
    print(f"wrote {plot(args.dirs, out, args.title)}")
    return 0


def _run_dir(text: str) -> Path:
    path = Path(text)
    if not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is not a folder")
    return path


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``train`` and ``plot`` to the top-level parser."""
    from soccer_marl.arguments import (
        non_negative_int,
        output_dir,
        output_file,
        positive_float,
        positive_int,
    )
    from soccer_marl.training.config import ALGORITHMS, TASKS

    t = sub.add_parser("train", help="train a racing or dribble policy with PPO (rsl-rl), TRPO, "
                                     "DDPG or SAC (Stable-Baselines3) over worker processes: "
                                     "checkpoints, curves, run card, exports")
    t.add_argument("task", choices=TASKS, help="the task to learn")
    t.add_argument("--algo", choices=list(ALGORITHMS),
                   help="the learner: ppo (rsl-rl), trpo (sb3-contrib), ddpg or sac "
                        "(stable-baselines3); picks the default config and must be the "
                        "config's (default: the config's; ppo without --config)")
    t.add_argument("--config", help="train config (YAML, a path or relative to configs/; "
                                    "default: train/ALGO-TASK.yaml)")
    t.add_argument("--seed", type=non_negative_int, help="seed (default: the config's)")
    t.add_argument("--workers", type=non_negative_int,
                   help="environment processes (0: in the trainer's; default: the config's)")
    t.add_argument("--envs", type=positive_int, help="copies of the environment "
                                                      "(default: the config's)")
    t.add_argument("--steps", type=positive_int, help="policy steps in all, the budget "
                                                       "(default: the config's)")
    t.add_argument("--max-minutes", type=positive_float, metavar="MINUTES",
                   help="a wall-clock budget as well, over all of the run's sessions: stop "
                        "after the iteration that passes it (default: the config's)")
    t.add_argument("--out", type=output_dir,
                   help="run folder (default: runs/train/CONFIG-seedS)")
    t.add_argument("--resume", type=_run_dir, metavar="DIR",
                   help="continue the run in DIR from its latest checkpoint")
    t.add_argument("--no-progress", action="store_true",
                   help="no progress line per iteration (progress.jsonl has them all)")
    t.set_defaults(func=_train)
    p = sub.add_parser("plot", help="training curves of run folders: return and episode "
                                    "length against steps, mean and spread over seeds")
    p.add_argument("dirs", nargs="+", type=_run_dir, metavar="DIR", help="run folders")
    p.add_argument("--out", type=output_file(".png"),
                   help="the figure file, PNG (default: DIR/curves.png of the first DIR)")
    p.add_argument("--title", help="the figure's title")
    p.set_defaults(func=_plot)
