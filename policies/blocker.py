"""A blocking defender: it keeps itself between the ball and the end line it defends.

The opponent the scripted dribbler is tried against (``benchmarks/scripted_dribbler.py``), and a
training opponent. From its own dribble observation alone (``soccer_marl.tasks.observations``:
the attacking frame, where it attacks +x and so defends the -x end line, the one its dribbler
attacks), each step without memory:

1. *Guard point*: on the line from the ball to the defended end line, ``stand_off`` from the
   ball. The line runs to the end line's nearest point, but no farther out than
   ``guard_width`` from the middle: the way a dribbler aims.
2. *Get there*: walk to the guard point, facing the way while far and the ball when near; when
   the ball lies on the way (it stands on the wrong side of the ball) it passes the ball
   ``ball_clearance`` off, so it never pushes the ball toward the line it defends.
3. *Manners*: it takes out any motion into the dribbler's body (closer than ``avoid_radius``)
   and never walks out of the area.

It never plays the ball on purpose: a positional defender that walks as fast as the dribbler
(``walk_speed``) but steps sideways slowly (``side_speed``) and turns at ``max_turn``, so a
dribbler that commits to going round it gets past; standing still in its way is what it
punishes. Parameters: :class:`BlockerConfig` (code defaults; hand-set, like the dribbler's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from policies.base import Policy
from policies.scripted import (
    Scene,
    avoid,
    blocking,
    check_non_negative,
    dribble_observation,
    inside,
    stay_inside,
    walk_to,
)
from soccer_marl.tasks.observations import DRIBBLE
from soccer_marl.world.field import DRIBBLE_AREA

_OPPONENT = (DRIBBLE.index("opponent_x"), DRIBBLE.index("opponent_y"))


@dataclass(frozen=True)
class BlockerConfig:
    """Geometry (m, rad) and gains of the blocker."""

    stand_off: float = 0.6  # guard point this far from the ball toward the defended line
    guard_width: float = 1.5  # the guarded line's points lie at most this far from the middle
    ball_clearance: float = 0.35  # pass the ball this far off when it lies on the way
    face_beyond: float = 1.0  # farther from the guard point than this: face the way it walks
    walk_speed: float = 0.5  # m/s forward
    side_speed: float = 0.2  # m/s sideways and backward
    position_gain: float = 1.5  # (m/s) per m of position error
    turn_gain: float = 2.0  # (rad/s) per rad of heading error
    max_turn: float = 1.0  # rad/s
    turn_in_place: float = 0.6  # rad of heading error beyond which it turns on the spot
    avoid_radius: float = 0.5  # m torso to torso: take out motion toward the dribbler ...
    avoid_gap: float = 0.3  # ... all of it at this distance ...
    avoid_speed: float = 0.1  # ... and step away from it this fast
    area_margin: float = 0.2  # keep its torso this far inside the area's lines

    def validate(self) -> None:
        """Raise ValueError on a negative or non-finite parameter or inconsistent radii."""
        check_non_negative("blocker", self)
        if self.avoid_gap >= self.avoid_radius:
            raise ValueError("blocker avoid_gap must be below avoid_radius")


class Blocker(Policy):
    """Stand on the ball's way to the defended end line, facing the ball (physical units)."""

    def __init__(self, config: BlockerConfig | None = None) -> None:
        self.config = config or BlockerConfig()
        self.config.validate()

    def guard_point(self, ball: tuple[float, float]) -> tuple[float, float]:
        """Where it stands for the ball at ``ball`` (attacking frame), inside the area."""
        c = self.config
        bx, by = ball
        gx, gy = DRIBBLE_AREA.x_min, min(max(by, -c.guard_width), c.guard_width)
        length = max(math.hypot(gx - bx, gy - by), 1e-6)
        return inside(bx + c.stand_off * (gx - bx) / length, by + c.stand_off * (gy - by) / length,
                      c.area_margin)

    def act(self, observation: np.ndarray) -> np.ndarray:
        c = self.config
        o = dribble_observation(observation, "Blocker")
        s = Scene.of(o)
        target = self.guard_point((s.bx, s.by))
        across = blocking(s, target, s.bx, s.by, c.ball_clearance)
        if across is not None:  # the ball on the way: pass it on the side it is not
            target = inside(s.bx - across[0] * c.ball_clearance,
                            s.by - across[1] * c.ball_clearance, c.area_margin)
        action = walk_to(s, target, math.atan2(s.by - s.y, s.bx - s.x), c)
        action = avoid(action, o[_OPPONENT[0]], o[_OPPONENT[1]], c.avoid_radius, c)
        return np.array(stay_inside(action, s, c), dtype=np.float32)
