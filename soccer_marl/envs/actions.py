"""Actions: walking requests (ux, uy, utheta), their spaces, validation and clipping.

Out-of-range values are clipped into the bounds (PPO-style Gaussian samples routinely leave
them); a wrong shape, NaN or an infinity is an error that names the agent. The walking engine
then saturates the request further (its own limits, e.g. 0.4 m/s backward).
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from soccer_marl.walking.params import Request


class UnknownAgentError(ValueError, KeyError):
    """An agent name that the environment does not have."""

    def __str__(self) -> str:  # KeyError would print the message quoted
        return str(self.args[0]) if self.args else ""


def action_space(limits: tuple[float, float, float], normalized: bool) -> spaces.Box:
    """Box of (ux, uy, utheta): +-limits (m/s, m/s, rad/s), or [-1, 1] when ``normalized``."""
    high = np.ones(3, dtype=np.float32) if normalized else np.asarray(limits, dtype=np.float32)
    return spaces.Box(-high, high, dtype=np.float32)


def to_request(action: object, limits: tuple[float, float, float], normalized: bool,
               who: str) -> Request:
    """``action`` as a request in m/s and rad/s, clipped into ``limits``: real numbers
    (integers are taken as floats); strings, booleans and complex numbers are refused."""
    try:
        a = np.asarray(action)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"action of {who!r} is not numeric: {action!r}") from exc
    if a.dtype.kind not in "fiu":
        raise ValueError(f"action of {who!r} must hold real numbers, got {action!r} "
                         f"(dtype {a.dtype})")
    a = a.astype(np.float64, copy=False)
    if a.shape != (3,):
        raise ValueError(f"action of {who!r} must have shape (3,) = (ux, uy, utheta), got "
                         f"shape {a.shape}")
    ux, uy, ut = a.tolist()
    if not (math.isfinite(ux) and math.isfinite(uy) and math.isfinite(ut)):
        raise ValueError(f"action of {who!r} must be finite, got {[ux, uy, ut]}")
    lx, ly, lt = limits
    if normalized:
        ux, uy, ut = ux * lx, uy * ly, ut * lt
    return (min(max(ux, -lx), lx), min(max(uy, -ly), ly), min(max(ut, -lt), lt))
