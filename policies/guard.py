"""A retreating goal-line guard: it waits just in front of the end line it defends.

A training and test opponent of a third style, beside ``policies.blocker`` (who stands off the
ball on its way to the line) and ``policies.pursuer`` (who goes for the ball anywhere). From its
own dribble observation alone (``soccer_marl.tasks.observations``: the attacking frame, where it
attacks +x and so defends the -x end line, the one its dribbler attacks), each step without
memory:

1. *Retreat and patrol*: it walks to its patrol point (:meth:`GoalLineGuard.patrol_point`),
   ``line_offset`` in front of the end line it defends, at the ball's y clamped to
   ``guard_width`` from the middle; facing the way while farther than ``face_beyond`` from
   it, the ball when nearer; round the ball when the ball lies on the way
   (``policies.pursuer.round_ball``), so it never walks the ball toward its own line.
2. *Clear*: only when the ball comes within ``reach`` of its torso and within ``danger`` of the
   line it defends, but no nearer the line than ``lost`` (a ball it cannot get behind without
   leaving the area; :meth:`GoalLineGuard.steps_in`), does it step into the ball: it tackles it
   as the pursuer does (``policies.pursuer.tackle_request``), from the side of its line,
   walking through the ball at ``tackle_speed`` toward +x of its frame.
3. It never walks out of the area (``stay_inside``: no walk farther out within ``area_margin``,
   0.3 m, of a line); it does not keep off the dribbler's body.

Its requests stay where the walking engine is at ease: ``walk_speed`` forward, ``side_speed``
sideways and backward (0.2 m/s: a ball pushed across in front of it can outrun it),
``max_turn`` turning. Parameters: :class:`GuardConfig` (code defaults, hand-set).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from policies.base import Policy
from policies.pursuer import TackleConfig, round_ball, tackle_request
from policies.scripted import Scene, dribble_observation, inside, stay_inside, walk_to
from soccer_marl.world.field import DRIBBLE_AREA


@dataclass(frozen=True)
class GuardConfig(TackleConfig):
    """The guard's parameters: :class:`policies.pursuer.TackleConfig`'s (it clears the ball as
    the pursuer tackles it), its patrol line and when it steps in (m)."""

    what: ClassVar[str] = "guard"

    aim_y: float = 2.5  # clear straight toward +x unless the ball is this far out or more
    area_margin: float = 0.3  # keep its torso this far inside the area's lines
    line_offset: float = 0.5  # patrol this far in front of the end line it defends ...
    guard_width: float = 2.5  # ... at the ball's y, at most this far from the middle
    reach: float = 0.8  # step into a ball this close to its torso ...
    danger: float = 1.5  # ... and this close to the end line it defends, ...
    lost: float = 0.35  # ... but not closer than this: it cannot get behind such a ball

    def validate(self) -> None:
        """Raise ValueError as :meth:`TackleConfig.validate` does, or on a patrol line outside
        the area's margin (``line_offset`` below ``area_margin``) or a step-in band that
        holds no ball (``lost`` not below ``danger``)."""
        super().validate()
        if self.line_offset < self.area_margin:
            raise ValueError("guard line_offset must be at least area_margin")
        if self.lost >= self.danger:
            raise ValueError("guard lost must be below danger")


class GoalLineGuard(Policy):
    """Patrol just in front of the end line it defends at the ball's y, facing the ball, and
    clear the ball toward +x of its frame when it comes within reach there (physical units)."""

    def __init__(self, config: GuardConfig | None = None) -> None:
        self.config = config or GuardConfig()
        self.config.validate()

    def patrol_point(self, ball: tuple[float, float]) -> tuple[float, float]:
        """Where it waits for the ball at ``ball`` (attacking frame): ``line_offset`` in front of
        the -x end line, at the ball's y clamped to ``guard_width`` from the middle, inside
        the area."""
        c = self.config
        y = min(max(ball[1], -c.guard_width), c.guard_width)
        return inside(DRIBBLE_AREA.x_min + c.line_offset, y, c.area_margin)

    def steps_in(self, s: Scene) -> bool:
        """Whether it goes for the ball in the scene ``s``: the ball within ``reach`` of its
        torso and within ``danger`` of the end line it defends, but not within ``lost``."""
        c = self.config
        near = math.hypot(s.bx - s.x, s.by - s.y) < c.reach
        return near and c.lost <= s.bx - DRIBBLE_AREA.x_min < c.danger

    def act(self, observation: np.ndarray) -> np.ndarray:
        c = self.config
        o = dribble_observation(observation, "GoalLineGuard")
        s = Scene.of(o)
        if self.steps_in(s):
            action = tackle_request(s, c)
        else:
            target = round_ball(s, self.patrol_point((s.bx, s.by)), c.ball_clearance,
                                c.area_margin)
            action = walk_to(s, target, math.atan2(s.by - s.y, s.bx - s.x), c)
        return np.array(stay_inside(action, s, c), dtype=np.float32)
