"""The walking skill: an action is a request (ux, uy, utheta) to the walking engine.

Units: m/s forward, m/s to the left, rad/s counter-clockwise, or fractions of the limits
(``normalized``). Out-of-range values are clipped into the limits (Gaussian policies' samples
routinely leave them); a wrong shape, NaN or an infinity, strings, booleans and complex numbers
are errors that name who acted; integers are taken as floats. The walking engine then saturates
the request further (its own limits, e.g. 0.4 m/s backward).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from soccer_marl.walking.params import REQUEST_LIMITS, Request


def is_normalized(policy: Any) -> bool:
    """Whether ``policy`` acts in fractions of the limits (its ``normalized`` attribute,
    default False: physical units)."""
    return bool(getattr(policy, "normalized", False))


class WalkSkill:
    """Walking requests within ``limits`` (m/s, m/s, rad/s)."""

    name = "walk"

    def __init__(self, limits: tuple[float, float, float] = REQUEST_LIMITS) -> None:
        self.limits = (float(limits[0]), float(limits[1]), float(limits[2]))
        self._limits = np.asarray(self.limits, dtype=np.float64)

    def space(self, normalized: bool) -> spaces.Box:
        """Box of (ux, uy, utheta): +-limits, or [-1, 1] when ``normalized``."""
        high = (np.ones(3, dtype=np.float32) if normalized
                else np.asarray(self.limits, dtype=np.float32))
        return spaces.Box(-high, high, dtype=np.float32)

    @staticmethod
    def _array(action: object, who: str) -> np.ndarray:
        """``action`` as a float array (float64 unless it already is one), or ValueError
        when it does not hold real numbers."""
        if type(action) is np.ndarray and action.dtype.kind == "f":  # what policies give
            return action
        try:
            a = np.asarray(action)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"action of {who!r} is not numeric: {action!r}") from exc
        if a.dtype.kind not in "fiu":
            raise ValueError(f"action of {who!r} must hold real numbers, got {action!r} "
                             f"(dtype {a.dtype})")
        return a.astype(np.float64, copy=False)

    def request(self, action: object, normalized: bool, who: str) -> Request:
        """``action`` (in fractions of the limits when ``normalized``) as a request in m/s
        and rad/s, checked and clipped into the limits."""
        a = self._array(action, who)
        if a.shape != (3,):
            raise ValueError(f"action of {who!r} must have shape (3,) = (ux, uy, utheta), got "
                             f"shape {a.shape}")
        ux, uy, ut = a.tolist()
        if not (math.isfinite(ux) and math.isfinite(uy) and math.isfinite(ut)):
            raise ValueError(f"action of {who!r} must be finite, got {[ux, uy, ut]}")
        lx, ly, lt = self.limits
        if normalized:
            ux, uy, ut = ux * lx, uy * ly, ut * lt
        return (min(max(ux, -lx), lx), min(max(uy, -ly), ly), min(max(ut, -lt), lt))

    def command(self, action: object, normalized: bool, who: str
                ) -> tuple[Request, float | None]:
        """``action`` as (the walking request, the kick's direction or None for no kick);
        walking alone never kicks (:class:`~soccer_marl.skills.kick.KickSkill` does)."""
        return self.request(action, normalized, who), None

    def squared_fractions(self, action: object, normalized: bool, who: str) -> float:
        """The size of ``action``'s walking request (clipped into the limits): each value as
        a fraction of its limit, squared, summed (0 to 3)."""
        walk = np.asarray(self.command(action, normalized, who)[0]) / self._limits
        return float(walk @ walk)

    def policy_request(self, policy: Any, observation: np.ndarray, who: str) -> Request:
        """The request ``policy`` makes for ``observation``."""
        return self.request(policy.act(observation), is_normalized(policy), who)

    def policy_command(self, policy: Any, observation: np.ndarray, who: str
                       ) -> tuple[Request, float | None]:
        """The :meth:`command` ``policy`` gives for ``observation``."""
        return self.command(policy.act(observation), is_normalized(policy), who)

    def action_for(self, policy: Any, observation: np.ndarray, normalized: bool) -> np.ndarray:
        """``policy``'s action for ``observation`` in the units an environment takes
        (``normalized``: fractions of the limits; else m/s and rad/s), unclipped: the
        environment checks and clips it."""
        action = np.asarray(policy.act(observation), dtype=np.float64)
        if is_normalized(policy) == normalized:
            return action
        return action / self._limits if normalized else action * self._limits
