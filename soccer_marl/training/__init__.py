"""Training: ``soccer-marl train`` (PPO with rsl-rl, or TRPO, DDPG and SAC with
Stable-Baselines3, over worker processes, the dribble curriculum, checkpoints, resume, run card,
exports) and ``soccer-marl plot`` (training curves). See docs/training.md.

Modules: :mod:`~soccer_marl.training.config` (the config schema and its rsl-rl form),
:mod:`~soccer_marl.training.base` (what every trainer keeps), :mod:`~soccer_marl.training.trainer`
(rsl-rl's PPO), :mod:`~soccer_marl.training.sb3` (Stable-Baselines3's learners),
:mod:`~soccer_marl.training.checkpoints`,
:mod:`~soccer_marl.training.run_card`, :mod:`~soccer_marl.training.export`,
:mod:`~soccer_marl.training.curves`, :mod:`~soccer_marl.training.console`,
:mod:`~soccer_marl.training.cli`.
"""

from __future__ import annotations
