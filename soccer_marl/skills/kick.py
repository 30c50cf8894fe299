"""The kicking skill: an action is a walking request and a kick request beside it.

An action is ``(ux, uy, utheta, kick, direction)``: the walk as the walking skill's
(:class:`~soccer_marl.skills.walk.WalkSkill`), then ``kick`` (a kick when above 0, within
[-1, 1]) and ``direction`` (rad from the robot's heading, within the kick's
``max_direction``; ``normalized``: a fraction of it). A walk-only action (three values) is a
walk without a kick, so the walking policies (Frozen, the scripted ones) play a task with
kicks too. The environment hands a kick to the robot's walking engine
(:meth:`~soccer_marl.walking.engine.WalkingEngine.kick`), which stops the walk, kicks with the
foot on the ball's side and walks on; a kick asked while one is under way is ignored.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from soccer_marl.skills.walk import WalkSkill, is_normalized
from soccer_marl.walking.kick import KickParams
from soccer_marl.walking.params import REQUEST_LIMITS, Request

#: Values of an action: the walk's three, then the kick's two.
SIZE = 5


class KickSkill(WalkSkill):
    """Walking requests within ``limits`` and kicks turned by up to ``max_direction``."""

    name = "kick"

    def __init__(self, limits: tuple[float, float, float] = REQUEST_LIMITS,
                 max_direction: float = KickParams().max_direction) -> None:
        super().__init__(limits)
        if not (math.isfinite(max_direction) and max_direction >= 0):
            raise ValueError(f"max_direction must be non-negative, got {max_direction!r}")
        self.max_direction = float(max_direction)
        self._scale = np.append(self._limits, (1.0, self.max_direction))

    def space(self, normalized: bool) -> spaces.Box:
        """Box of (ux, uy, utheta, kick, direction)."""
        walk = super().space(normalized)
        turn = 1.0 if normalized else self.max_direction
        high = np.append(walk.high, (1.0, turn)).astype(np.float32)
        return spaces.Box(-high, high, dtype=np.float32)

    def command(self, action: object, normalized: bool, who: str
                ) -> tuple[Request, float | None]:
        a = self._array(action, who)
        if a.shape == (3,):
            return self.request(a, normalized, who), None
        if a.shape != (SIZE,):
            raise ValueError(f"action of {who!r} must have shape (5,) = (ux, uy, utheta, kick, "
                             f"direction), or (3,) for a walk without a kick; got shape "
                             f"{a.shape}")
        request = self.request(a[:3], normalized, who)
        kick, direction = float(a[3]), float(a[4])
        if not (math.isfinite(kick) and math.isfinite(direction)):
            raise ValueError(f"action of {who!r} must be finite, got {a.tolist()}")
        if kick <= 0.0:
            return request, None
        if normalized:
            direction *= self.max_direction
        return request, min(max(direction, -self.max_direction), self.max_direction)

    def physical(self, action: object, normalized: bool, who: str) -> np.ndarray:
        """``action`` (five values, or three for a walk without a kick) checked (shape, real
        and finite numbers) as the five values in physical units (m/s, rad/s; kick value,
        rad), unclipped; a walk's kick value is 0 (no kick) and its direction 0."""
        a = self._array(action, who)
        if a.shape == (3,):
            a = np.append(a, (0.0, 0.0))
        if a.shape != (SIZE,):
            raise ValueError(f"action of {who!r} must have shape (5,) = (ux, uy, utheta, kick, "
                             f"direction), or (3,) for a walk without a kick; got shape "
                             f"{a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action of {who!r} must be finite, got {a.tolist()}")
        return self.in_units(a, normalized, False)

    def in_units(self, action: np.ndarray, normalized: bool, to_normalized: bool
                 ) -> np.ndarray:
        """``action`` (one or a batch of rows of 3 or 5 values, in fractions of the limits
        when ``normalized``) in fractions (``to_normalized``) or in physical units."""
        action = np.asarray(action, dtype=np.float64)
        if normalized == to_normalized:
            return action
        scale = self._scale[:action.shape[-1]]
        return action / scale if to_normalized else action * scale

    def action_for(self, policy: object, observation: np.ndarray, normalized: bool
                   ) -> np.ndarray:
        action = policy.act(observation)  # type: ignore[attr-defined]
        return self.in_units(action, is_normalized(policy), normalized)
