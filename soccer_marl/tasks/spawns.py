"""Where the dribble task puts the ball and the robots at a reset (original-system.md).

* Ball: uniformly at a random angle, at a distance U[0, ``ball_radius``] from the centre.
* Learner: offset from the ball by |dx| in (0.75 c, 1.6 c), |dy| in (0.75 c, 1.25 c), random
  signs, random heading; ``c`` is the curriculum's spawn scale.
* Opponent: offset from the ball by |dx| in (1, 2) f, |dy| in (0.75, 1.5) f, random signs, facing
  the ball; ``f`` is the curriculum's opponent spawn scale. In a match of teams every robot but
  the learner takes an opponent's spawn, clear of the robots placed before it.

Positions are kept ``margin`` inside the area. Pure functions of a generator, so that tests and
tools can reproduce a reset. Settings that cannot work in the 8 x 6 m area (a margin that leaves
no room, a ball spawned outside, robots on top of each other) are refused when the config is
built (:meth:`SpawnConfig.validate`, :func:`check_spawns`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from soccer_marl.world.field import DRIBBLE_AREA, Rect

Pose = tuple[float, float, float]  # x (m), y (m), yaw (rad)

#: m between two torso centres below which standing Naos touch: each reaches about 0.18 m from
#: its torso centre, arms included.
ROBOT_CLEARANCE = 0.4
#: Seeded trial resets that :func:`check_spawns` draws.
CHECK_DRAWS = 32


class SpawnError(ValueError):
    """No opponent spawn keeps ``min_separation`` from the other robots."""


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
        self._check_area(DRIBBLE_AREA)

    def _check_area(self, area: Rect) -> None:
        half = min(area.x_max - area.x_min, area.y_max - area.y_min) / 2
        if self.ball_radius >= half:
            raise ValueError(f"spawn.ball_radius={self.ball_radius:g} m spawns the ball outside "
                             f"the {_size(area)} area; it must be below {half:g} m")
        if self.min_separation < ROBOT_CLEARANCE:
            raise ValueError(f"spawn.min_separation={self.min_separation:g} m lets the robots "
                             f"spawn on top of each other; it must be at least "
                             f"{ROBOT_CLEARANCE:g} m")
        room = 2 * (half - self.margin)
        if room < self.min_separation - 1e-9:
            raise ValueError(f"spawn.margin={self.margin:g} m leaves {max(room, 0.0):g} m of the "
                             f"{_size(area)} area for the robots, less than "
                             f"spawn.min_separation={self.min_separation:g} m; it must be at "
                             f"most {half - self.min_separation / 2:g} m")


def _size(area: Rect) -> str:
    return f"{area.x_max - area.x_min:g} x {area.y_max - area.y_min:g} m"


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
                   config: SpawnConfig, avoid: Sequence[tuple[float, float]] = ()) -> Pose:
    """The opponent's pose near ``ball``, distances scaled by ``scale``, facing the ball, at
    least ``min_separation`` from each point of ``avoid`` (the robots placed already), redrawn
    up to ``max_tries`` times; SpawnError when no draw keeps that distance."""
    for _ in range(config.max_tries):
        x, y = _inside(ball[0] + _signed(rng, config.opponent_x, scale),
                       ball[1] + _signed(rng, config.opponent_y, scale), config.margin)
        if all(math.hypot(x - ax, y - ay) >= config.min_separation for ax, ay in avoid):
            return x, y, math.atan2(ball[1] - y, ball[0] - x)
    raise SpawnError(f"no opponent spawn {config.min_separation:g} m (spawn.min_separation) "
                     f"from the other robots in spawn.max_tries={config.max_tries} draws at "
                     f"opponent scale {scale:g}: widen spawn.opponent_x / opponent_y or lower "
                     f"spawn.margin")


def spawn_match(rng: np.random.Generator, config: SpawnConfig, scales: tuple[float, float],
                robots: int = 2) -> tuple[tuple[float, float], list[Pose]]:
    """The ball and ``robots`` poses: the learner's first (scale ``scales[0]``), then each other
    robot at an opponent's spawn (scale ``scales[1]``) clear of every robot placed before. A
    draw whose last robots find no room (a ball near the area's edge crowds a team's spawns)
    is drawn afresh, ball included, up to ``max_tries`` times; then the SpawnError."""
    for attempt in range(config.max_tries):
        ball = spawn_ball(rng, config)
        poses = [spawn_learner(rng, ball, scales[0], config)]
        try:
            for _ in range(robots - 1):
                poses.append(spawn_opponent(rng, ball, scales[1], config,
                                            avoid=[p[:2] for p in poses]))
        except SpawnError:
            if attempt == config.max_tries - 1:
                raise
            continue
        return ball, poses
    raise SpawnError("spawn.max_tries must be at least 1")


def check_spawns(config: SpawnConfig, scales: Sequence[tuple[float, float]],
                 robots: int = 2) -> None:
    """Draw :data:`CHECK_DRAWS` seeded resets of ``robots`` robots at each (learner, opponent)
    scale pair; ValueError naming the settings when a reset cannot place the robots apart."""
    rng = np.random.default_rng(0)
    for learner_scale, opponent_scale in scales:
        for _ in range(CHECK_DRAWS):
            try:
                spawn_match(rng, config, (learner_scale, opponent_scale), robots)
            except SpawnError as exc:
                raise SpawnError(f"the spawn settings put the robots on top of each other at "
                                 f"spawn scales ({learner_scale:g}, {opponent_scale:g}) with "
                                 f"{robots} robots: {exc}") from None
