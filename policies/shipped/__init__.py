"""Learned policies shipped with soccer-marl, each a TorchScript export beside its run card.

``<name>.pt`` is the export (``policies.loading.load_policy`` reads it, metadata embedded) and
``<name>.run.yaml`` the training run's card (config, seed, commit, steps, wall-clock, results);
the evaluation that chose it is recorded under ``benchmarks/results/`` (``racing.json``,
``suite.json``, ``soccer.json``).
Every name here is registered in :mod:`policies`, so ``make_policy("ppo-racing")`` and
``soccer-marl eval racing ppo-racing`` play it.
"""

from __future__ import annotations

from pathlib import Path

#: Shipped names: (the task it plays, a one-line description).
SHIPPED: dict[str, tuple[str, str]] = {
    "ppo-racing": ("racing", "PPO (rsl-rl) racing policy, 600k steps, seed 0: the best of 3 seeds"),
    "ppo-dribble": ("dribble", "PPO (rsl-rl) dribble policy, a residual on the scripted "
                               "dribbler, 3M steps with the curriculum and its mixture of "
                               "opponents, seed 0: the best of 2 seeds by the worst dribble "
                               "rate over the suite"),
    "ppo-soccer": ("game", "PPO (rsl-rl) soccer player, a residual on the scripted player, "
                           "3M steps with the curriculum and its mixture of opponents, seed 0"),
}


def shipped_file(name: str) -> Path:
    """The export of shipped policy ``name``."""
    if name not in SHIPPED:
        raise ValueError(f"no shipped policy {name!r}; shipped: {sorted(SHIPPED)}")
    return Path(__file__).with_name(f"{name}.pt")
