"""Residual policies: a base policy's walking request plus a learned correction.

A residual learner (Silver et al. 2018, "Residual Policy Learning"; Johannink et al. 2019,
"Residual Reinforcement Learning for Robot Control") starts from a controller that already
works and learns only what it gets wrong. Here the base is a hand-coded policy (the scripted
dribbler, ``configs/train/ppo-dribble.yaml``) and the correction a network trained by PPO. With
an environment's ``action_base`` set (``configs/env/dribble.yaml``), each agent's action is the
correction and the environment adds its base's request (:meth:`Residual.total`); a policy file
whose metadata names an ``action_base`` loads as a :class:`Residual` and plays anywhere a policy
is named, its request the same sum.

Both the base's request and the correction are checked and clipped into the limits before they
are added (the skill's :meth:`~soccer_marl.skills.WalkSkill.request`), and the sum after, as the
environment clips any action.

In the game (``skill`` a :class:`~soccer_marl.skills.KickSkill`) the kick's two values are
corrections too: the direction is the base's plus the correction's, and the kick value the
base's plus :data:`KICK_REACH` times the correction's (each clipped into [-1, 1] first; a
kick when the sum is above 0). So a correction near zero keeps the base's decisions, a base's
"no kick" (``policies.game_player.NO_KICK``, -1) lies a whole unit below the threshold, and
the correction's full range can still kick where the base would not, or hold back a kick the
base would make.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from policies.base import Policy, is_policy
from policies.game_player import NO_KICK
from soccer_marl.skills.kick import SIZE as KICK_SIZE
from soccer_marl.skills.kick import KickSkill
from soccer_marl.skills.walk import WalkSkill
from soccer_marl.skills.walk import is_normalized as _normalized
from soccer_marl.walking.params import REQUEST_LIMITS, Request

#: How far the correction's kick value moves the base's (the correction's range is [-1, 1]).
KICK_REACH = 2.0


class Residual(Policy):
    """``base``'s request plus ``correction``'s (both policies, in their own units); ``act``
    returns m/s and rad/s. Attributes it lacks are the correction's (a network's ``path``,
    ``input_size``, ``metadata``), so it stands in for the network it wraps."""

    normalized = False

    def __init__(self, base: Any, correction: Any = None,
                 limits: tuple[float, float, float] = REQUEST_LIMITS,
                 skill: WalkSkill | None = None) -> None:
        """``correction`` None: only :meth:`total` and :meth:`command` are of use (an
        environment's base); ``skill``: the task's (default: walking within ``limits``)."""
        for role, p in (("base", base), ("correction", correction)):
            if p is not None and not is_policy(p):
                raise ValueError(f"the residual's {role} {p!r} is not a policy: it needs "
                                 f"callable reset() and act()")
        self.base = base
        self.correction = correction
        self.skill = skill if skill is not None else WalkSkill(limits)

    def reset(self) -> None:
        self.base.reset()
        if self.correction is not None:
            self.correction.reset()

    def total(self, observation: np.ndarray, correction: Any) -> Request:
        """The base's request for ``observation`` plus ``correction`` (m/s, rad/s), each
        checked and clipped into the limits before they are added, and the sum after."""
        base = self.skill.policy_request(self.base, observation, "the residual's base")
        extra = self.skill.request(correction, False, "the residual's correction")
        return self.skill.request(np.add(base, extra), False, "the residual")

    def _kick_sum(self, base: np.ndarray, correction: np.ndarray) -> np.ndarray:
        """The game's action (m/s, rad/s; kick value, rad): ``base`` plus ``correction`` (both
        physical, five values or a walk's three), walk and kick values each clipped, then
        summed, and each sum clipped into its range as the environment would."""
        skill = self.skill
        assert isinstance(skill, KickSkill)
        if np.shape(base) == (3,):  # a walk-only base never kicks
            base = np.append(base, (NO_KICK, 0.0))
        base = skill.physical(base, False, "the residual's base")
        extra = skill.physical(correction, False, "the residual's correction")
        walk = skill.request(np.add(skill.request(base[:3], False, "the residual's base"),
                                    skill.request(extra[:3], False, "the residual's correction")),
                             False, "the residual")
        turn = skill.max_direction
        kick = np.clip(base[3], -1.0, 1.0) + KICK_REACH * np.clip(extra[3], -1.0, 1.0)
        direction = np.clip(base[4], -turn, turn) + np.clip(extra[4], -turn, turn)
        kick, direction = np.clip(kick, -1.0, 1.0), np.clip(direction, -turn, turn)
        return np.array([*walk, kick, direction], dtype=np.float64)

    def command(self, observation: np.ndarray, action: Any, normalized: bool, who: str
                ) -> tuple[Request, float | None]:
        """The walking request and the kick (None: none) of the correction ``action`` (in
        fractions of the limits when ``normalized``) on top of the base's for
        ``observation``."""
        skill = self.skill
        if isinstance(skill, KickSkill):
            physical = skill.physical(action, normalized, who)
            base = skill.action_for(self.base, observation, False)
            return skill.command(self._kick_sum(base, physical), False, who)
        return self.total(observation, skill.request(action, normalized, who)), None

    def act(self, observation: np.ndarray) -> np.ndarray:
        if self.correction is None:
            raise ValueError("this residual has no correction policy: it serves an "
                             "environment's action_base, which calls total()")
        if isinstance(self.skill, KickSkill):
            base = self.skill.action_for(self.base, observation, False)
            extra = self.skill.action_for(self.correction, observation, False)
            return np.asarray(self._kick_sum(base, extra), dtype=np.float32)
        extra = self.skill.policy_request(self.correction, observation,
                                          "the residual's correction")
        return np.asarray(self.total(observation, extra), dtype=np.float32)

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        """One row per environment: the base and the correction each act on the batch (so a
        base with per-episode memory keeps one per row)."""
        if self.correction is None:
            return self.act(observations)  # raises: no correction
        obs = np.asarray(observations)
        if obs.ndim != 2:
            raise ValueError(f"act_batch expects observations[N, d], got shape {obs.shape}")
        skill = self.skill
        if isinstance(skill, KickSkill):
            bases = skill.in_units(_batch(self.base, obs), _normalized(self.base), False)
            extras = skill.in_units(_batch(self.correction, obs), _normalized(self.correction),
                                    False)
            return np.asarray([self._kick_sum(b, c) for b, c in zip(bases, extras, strict=True)],
                              dtype=np.float32).reshape(len(obs), KICK_SIZE)
        rows = []
        for b, c in zip(_batch(self.base, obs), _batch(self.correction, obs), strict=True):
            total = np.add(skill.request(b, _normalized(self.base), "the residual's base"),
                           skill.request(c, _normalized(self.correction),
                                         "the residual's correction"))
            rows.append(skill.request(total, False, "the residual"))
        return np.asarray(rows, dtype=np.float32).reshape(len(obs), 3)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("base", "correction", "skill"):
            raise AttributeError(name)
        return getattr(self.correction, name)

    def __repr__(self) -> str:
        return f"Residual(base={self.base!r}, correction={self.correction!r})"


def _batch(policy: Any, observations: np.ndarray) -> np.ndarray:
    """``policy``'s actions for a batch: its ``act_batch``, else ``act`` row by row (a policy
    needs only ``reset`` and ``act``)."""
    batch = getattr(policy, "act_batch", None)
    if callable(batch):
        return np.asarray(batch(observations))
    return np.stack([np.asarray(policy.act(o)) for o in observations])
