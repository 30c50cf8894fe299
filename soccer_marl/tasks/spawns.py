"""Where the dribble task puts the ball and the robots at a reset (original-system.md).

* Ball: uniformly at a random angle, at a distance U[0, ``ball_radius``] from the centre.
* Learner: offset from the ball by |dx| in (0.75 c, 1.6 c), |dy| in (0.75 c, 1.25 c), random
  signs, random heading; ``c`` is the curriculum's spawn scale.
* Opponent: offset from the ball by |dx| in (1, 2) f, |dy| in (0.75, 1.5) f, random signs, facing
  the ball; ``f`` is the curriculum's opponent spawn scale.

Positions are kept ``margin`` inside the area. Pure functions of a generator, so that tests and
tools can reproduce a reset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from soccer_marl.world.field import DRIBBLE_AREA, Rect

Pose = tuple[float, float, float]  # x (m), y (m), yaw (rad)


@dataclass(frozen=True)
class SpawnConfig:
    """Spawn ranges (m, before scaling) of the dribble task."""

    ball_radius: float = 1.0
    learner_x: tuple[float, float] = (0.75, 1.6)
    learner_y: tuple[float, float] = (0.75, 1.25)
    opponent_x: tuple[float, float] = (1.0, 2.0)
    opponent_y: tuple[float, float] = (0.75, 1.5)
    margin: float = 0.3  # keep spawned torsos this far inside the area
    min_separation: float = 0.6  # m between the two torsos; the opponent is redrawn until so
    max_tries: int = 50

    def validate(self) -> None:
        for name in ("learner_x", "learner_y", "opponent_x", "opponent_y"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"spawn range {name} must satisfy 0 <= low <= high")
        if self.ball_radius < 0 or self.margin < 0 or self.min_separation < 0:
            raise ValueError("ball_radius, margin and min_separation must be non-negative")
        if self.max_tries < 1:
            raise ValueError("max_tries must be >= 1")


def _signed(rng: np.random.Generator, bounds: tuple[float, float], scale: float) -> float:
    value = rng.uniform(bounds[0], bounds[1]) * scale
    return value if rng.random() < 0.5 else -value


def _inside(x: float, y: float, margin: float, area: Rect = DRIBBLE_AREA) -> tuple[float, float]:
    return (min(max(x, area.x_min + margin), area.x_max - margin),
            min(max(y, area.y_min + margin), area.y_max - margin))


def spawn_ball(rng: np.random.Generator, config: SpawnConfig) -> tuple[float, float]:
    """The ball's position."""
    r = rng.uniform(0.0, config.ball_radius)
    a = rng.uniform(-math.pi, math.pi)
    return r * math.cos(a), r * math.sin(a)


def spawn_learner(rng: np.random.Generator, ball: tuple[float, float], scale: float,
                  config: SpawnConfig) -> Pose:
    """The learner's pose near ``ball``, distances scaled by ``scale``, random heading."""
    x, y = _inside(ball[0] + _signed(rng, config.learner_x, scale),
                   ball[1] + _signed(rng, config.learner_y, scale), config.margin)
    return x, y, rng.uniform(-math.pi, math.pi)


def spawn_opponent(rng: np.random.Generator, ball: tuple[float, float], scale: float,
                   config: SpawnConfig, avoid: tuple[float, float] | None = None) -> Pose:
    """The opponent's pose near ``ball``, distances scaled by ``scale``, facing the ball, at
    least ``min_separation`` from ``avoid`` (the other robot) when a draw allows it."""
    x = y = 0.0
    for _ in range(config.max_tries):
        x, y = _inside(ball[0] + _signed(rng, config.opponent_x, scale),
                       ball[1] + _signed(rng, config.opponent_y, scale), config.margin)
        if avoid is None or math.hypot(x - avoid[0], y - avoid[1]) >= config.min_separation:
            break
    return x, y, math.atan2(ball[1] - y, ball[0] - x)
