"""A hand-coded dribbler that works from the dribble observation alone.

It walks to a point behind the ball on the line through the ball along its attacking direction
(+x of its own frame), going around the ball when it starts in front of it, turns to face +x
and walks through the ball, steering to keep the ball in front of its torso. It stands in for
ITAndroids' private dribble behaviour (the curriculum's "scripted" stage); parameters are in
``configs/policies/scripted.yaml``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from policies.base import Policy
from soccer_marl.config import load
from soccer_marl.tasks.observations import DRIBBLE, wrap

_X, _Y, _YAW = DRIBBLE.index("x"), DRIBBLE.index("y"), DRIBBLE.index("yaw")
_BX, _BY = DRIBBLE.index("ball_x"), DRIBBLE.index("ball_y")


@dataclass(frozen=True)
class ScriptedConfig:
    """Geometry (m, rad) and gains of the scripted dribbler."""

    behind: float = 0.3  # approach point this far behind the ball
    detour: float = 0.45  # lateral clearance when going around the ball
    face_beyond: float = 0.5  # farther from the target than this: face the way it walks
    walk_speed: float = 0.5  # m/s, most forward speed on the way to the approach point
    side_speed: float = 0.15  # m/s, most sideways speed
    position_gain: float = 1.5  # (m/s) per m of position error
    turn_gain: float = 2.0  # (rad/s) per rad of heading error
    max_turn: float = 1.0  # rad/s
    turn_in_place: float = 0.6  # rad of heading error beyond which it turns on the spot
    push_window: float = 0.7  # push while the ball is up to this far ahead ...
    push_width: float = 0.15  # ... and at most this far to the side ...
    push_heading: float = 0.35  # ... and the heading is within this of +x
    push_speed: float = 0.4  # m/s forward while pushing
    push_lateral_gain: float = 2.0  # (m/s) per m of ball offset while pushing
    push_turn_gain: float = 1.5  # (rad/s) per rad of heading error while pushing

    def validate(self) -> None:
        for name, value in vars(self).items():
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"scripted dribbler {name} must be non-negative, got {value}")


def load_scripted_config(path: str | None = "policies/scripted.yaml",
                         **overrides: float) -> ScriptedConfig:
    """The shipped parameters (or the YAML at ``path``; None: code defaults) with overrides."""
    return load(ScriptedConfig, path, **overrides)


def _clip(v: float, bound: float) -> float:
    return min(max(v, -bound), bound)


class ScriptedDribbler(Policy):
    """Approach behind the ball, face +x, push through it (physical units)."""

    def __init__(self, config: ScriptedConfig | None = None) -> None:
        self.config = config or load_scripted_config()

    def act(self, observation: np.ndarray) -> np.ndarray:
        c = self.config
        o = np.asarray(observation, dtype=np.float64)
        if o.shape != (DRIBBLE.size,):
            raise ValueError(f"ScriptedDribbler needs a dribble observation of shape "
                             f"({DRIBBLE.size},), got {o.shape}")
        x, y, yaw, ball_fx, ball_fy = o[_X], o[_Y], o[_YAW], o[_BX], o[_BY]
        if 0.0 < ball_fx < c.push_window and abs(ball_fy) < c.push_width \
                and abs(yaw) < c.push_heading:
            return np.array([c.push_speed, _clip(c.push_lateral_gain * ball_fy, c.side_speed),
                             _clip(-c.push_turn_gain * yaw, c.max_turn)], dtype=np.float32)
        cy, sy = math.cos(yaw), math.sin(yaw)
        bx, by = x + cy * ball_fx - sy * ball_fy, y + sy * ball_fx + cy * ball_fy
        tx, ty = bx - c.behind, by
        if x > bx - 0.5 * c.behind:  # not behind the ball yet: pass it on the near side
            ty = by + (c.detour if y >= by else -c.detour)
        dx, dy = tx - x, ty - y
        distance = math.hypot(dx, dy)
        heading = math.atan2(dy, dx) if distance > c.face_beyond else 0.0
        error = wrap(heading - yaw)
        turn = _clip(c.turn_gain * error, c.max_turn)
        if abs(error) > c.turn_in_place:  # facing away: turn on the spot first
            return np.array([0.0, 0.0, turn], dtype=np.float32)
        ex, ey = cy * dx + sy * dy, -sy * dx + cy * dy
        ux = min(max(c.position_gain * ex, -c.side_speed), c.walk_speed)
        return np.array([ux, _clip(c.position_gain * ey, c.side_speed), turn],
                        dtype=np.float32)
