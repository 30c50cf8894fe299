"""A pursuing defender: it goes for the ball and takes it away, bodies and all.

A training and test opponent of another style than ``policies.blocker``. From its own dribble
observation alone (``soccer_marl.tasks.observations``: the attacking frame, where it attacks +x
and so defends the -x end line, the one its dribbler attacks), each step without memory:

1. *Chase*: farther than ``chase_radius`` from the ball it walks straight at the ball, facing it
   (turning on the spot first when it faces more than ``turn_in_place`` away), at its full
   walking speed ``walk_speed``.
2. *Tackle* (:func:`tackle_request`): closer, it gets to the ball from the side that faces the
   line it defends: to the point ``behind`` the ball on the clearing line
   (:func:`clear_direction`: toward its own +x, the end line its dribbler defends), passing the
   ball ``ball_clearance`` off when the ball lies on the way, so it never walks the ball toward
   the line it defends. Once there, facing along the line, it walks through the ball at
   ``tackle_speed`` toward the point ``through`` beyond it: it plays the ball back the way the
   dribbler came, into the dribbler's body when that is in the way.
3. *No manners*: unlike the blocker it does not keep off the dribbler's body; it only never
   walks out of the area (``stay_inside``: no walk farther out within ``area_margin`` of a line).

Its requests stay where the walking engine is at ease: ``walk_speed`` forward (0.4 m/s, a little
under the scripted dribbler's 0.5), ``side_speed`` sideways and backward, ``max_turn`` turning
(0.7 rad/s). Parameters: :class:`PursuerConfig` (code defaults, hand-set against the scripted
dribbler so that it dribbles past about half the time). :class:`TackleConfig`,
:func:`clear_direction`, :func:`round_ball`, :func:`tackle` and :func:`tackle_request` serve
``policies.guard`` too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from policies.base import Policy
from policies.scripted import (
    Scene,
    blocking,
    check_non_negative,
    clip,
    dribble_observation,
    inside,
    stay_inside,
    walk_to,
)
from soccer_marl.tasks.observations import DRIBBLE, wrap
from soccer_marl.world.field import DRIBBLE_AREA

_BALL_DISTANCE = DRIBBLE.index("distance_self_ball")


@dataclass(frozen=True)
class TackleConfig:
    """Geometry (m, rad), speeds and gains of a defender that tackles the ball (:func:`tackle`,
    :func:`tackle_request`): what the pursuer and the goal-line guard share. The walking
    defaults (speeds, gains, ``max_turn``, ``turn_in_place``, ``area_margin``) are the
    blocker's; each defender's config sets what differs."""

    what: ClassVar[str] = "defender"  # its name in error messages

    behind: float = 0.25  # tackle from this far behind the ball, on its defended side ...
    through: float = 0.5  # ... walking to the point this far beyond the ball
    ball_clearance: float = 0.3  # pass the ball this far off when it lies on the way
    push_window: float = 0.6  # walk through while the ball is up to this far ahead ...
    push_width: float = 0.15  # ... at most this far off the clearing line ...
    push_heading: float = 0.5  # ... and its heading within this of the clearing direction
    aim_y: float = 1.5  # clear toward the +x end line no farther out than this from the middle
    max_clear_angle: float = 1.0  # most angle of the clearing direction from +x
    face_beyond: float = 0.6  # farther from its target than this: face the way it walks
    walk_speed: float = 0.5  # m/s forward
    tackle_speed: float = 0.3  # m/s forward while walking through the ball
    side_speed: float = 0.2  # m/s sideways and backward
    position_gain: float = 1.5  # (m/s) per m of position error
    turn_gain: float = 2.0  # (rad/s) per rad of heading error
    max_turn: float = 1.0  # rad/s
    turn_in_place: float = 0.6  # rad of heading error beyond which it turns on the spot
    area_margin: float = 0.2  # keep its torso this far inside the area's lines

    def validate(self) -> None:
        """Raise ValueError on a negative or non-finite parameter, or a walk-through point
        that does not lie beyond the ball (``through`` must be positive)."""
        check_non_negative(self.what, self)
        if self.through <= 0:
            raise ValueError(f"{self.what} through must be positive (a point beyond the ball)")


@dataclass(frozen=True)
class PursuerConfig(TackleConfig):
    """The pursuer's parameters: :class:`TackleConfig`'s, a chase radius, and a slower walk
    and turn than the blocker's (so that a dribbler can beat it)."""

    what: ClassVar[str] = "pursuer"

    walk_speed: float = 0.4  # m/s forward: its full speed, a little under the dribbler's
    max_turn: float = 0.7  # rad/s
    chase_radius: float = 1.0  # farther from the ball than this: walk straight at it


def clear_direction(ball: tuple[float, float], aim_y: float, max_angle: float) -> float:
    """The direction (rad, attacking frame) to play the ball at ``ball`` away in: toward the
    nearest point of the +x end line (the line the defender attacks) no farther than ``aim_y``
    from the middle, at most ``max_angle`` from +x."""
    bx, by = ball
    aim = min(max(by, -aim_y), aim_y)
    return clip(math.atan2(aim - by, max(DRIBBLE_AREA.x_max - bx, 0.5)), max_angle)


def round_ball(s: Scene, target: tuple[float, float], clearance: float, margin: float
               ) -> tuple[float, float]:
    """``target``, or, when the ball lies within ``clearance`` of the straight walk there, the
    point ``clearance`` beside the ball on the side of the walk it is not (inside the area)."""
    across = blocking(s, target, s.bx, s.by, clearance)
    if across is None:
        return target
    return inside(s.bx - across[0] * clearance, s.by - across[1] * clearance, margin)


def tackle(s: Scene, theta: float, c: TackleConfig) -> tuple[tuple[float, float], bool]:
    """Where to walk to play the ball in direction ``theta`` (rad, attacking frame), and
    whether that walks through the ball: the point ``c.through`` beyond the ball (True) when
    it stands behind the ball (up to ``c.push_window``, within ``c.push_width`` of the line)
    facing within ``c.push_heading`` of ``theta``; else (False) the point ``c.behind`` behind
    the ball (inside the area), round the ball when it lies on the way (:func:`round_ball`)."""
    ct, st = math.cos(theta), math.sin(theta)
    along = ct * (s.x - s.bx) + st * (s.y - s.by)  # own place from the ball, along theta
    across = -st * (s.x - s.bx) + ct * (s.y - s.by)
    if -c.push_window < along < 0.0 and abs(across) < c.push_width \
            and abs(wrap(theta - s.yaw)) < c.push_heading:
        return (s.bx + ct * c.through, s.by + st * c.through), True
    behind = inside(s.bx - ct * c.behind, s.by - st * c.behind, c.area_margin)
    return round_ball(s, behind, c.ball_clearance, c.area_margin), False


def tackle_request(s: Scene, c: TackleConfig) -> list[float]:
    """The request that tackles the ball: toward :func:`tackle`'s target for the clearing
    direction (:func:`clear_direction` with ``c.aim_y``, ``c.max_clear_angle``), facing that
    direction within ``c.face_beyond`` of the target (the way it walks when farther), forward at
    most ``c.tackle_speed`` while walking through the ball."""
    theta = clear_direction((s.bx, s.by), c.aim_y, c.max_clear_angle)
    target, through = tackle(s, theta, c)
    action = walk_to(s, target, theta, c)
    if through:
        action[0] = min(action[0], c.tackle_speed)
    return action


class Pursuer(Policy):
    """Chase the ball straight, then tackle it from the side of the line it defends and walk
    through it toward +x of its frame, body contact included (physical units)."""

    def __init__(self, config: PursuerConfig | None = None) -> None:
        self.config = config or PursuerConfig()
        self.config.validate()

    def act(self, observation: np.ndarray) -> np.ndarray:
        c = self.config
        o = dribble_observation(observation, "Pursuer")
        s = Scene.of(o)
        if o[_BALL_DISTANCE] > c.chase_radius:
            action = walk_to(s, (s.bx, s.by), math.atan2(s.by - s.y, s.bx - s.x), c)
        else:
            action = tackle_request(s, c)
        return np.array(stay_inside(action, s, c), dtype=np.float32)
