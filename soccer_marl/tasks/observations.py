"""Named observation layouts of the tasks, and the egocentric frames they are expressed in.

Every component has a name, a unit and finite bounds; observations are float32 vectors in the
order of the names, clipped into the bounds. Look components up by name rather than by index::

    from soccer_marl.tasks.observations import DRIBBLE
    ball_x = obs[DRIBBLE.index("ball_x")]

Frames:

* *track frame* (racing): x along the track from the start line, y to the left, yaw from +x.
* *attacking frame* (dribble): the field frame turned so that the agent attacks +x; for the
  agent that attacks -x it is the field frame rotated by 180 degrees about the centre.
* *body frame*: the robot's torso frame projected on the ground (x forward, y left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

#: Bounds (m, m/s, rad/s) shared by the layouts; observations are clipped into them.
POSITION_BOUND = 12.0
HEIGHT_BOUND = 1.0
SPEED_BOUND = 5.0
TURN_RATE_BOUND = 20.0
DISTANCE_BOUND = 20.0


@dataclass(frozen=True)
class Component:
    """One named entry of an observation vector."""

    name: str
    low: float
    high: float
    unit: str
    description: str


@dataclass(frozen=True)
class ObservationLayout:
    """The ordered components of one task's observation."""

    task: str
    components: tuple[Component, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.components)

    @property
    def size(self) -> int:
        return len(self.components)

    @property
    def low(self) -> np.ndarray:
        return np.array([c.low for c in self.components], dtype=np.float32)

    @property
    def high(self) -> np.ndarray:
        return np.array([c.high for c in self.components], dtype=np.float32)

    def index(self, name: str) -> int:
        """Position of component ``name``; unknown names raise KeyError listing the known ones."""
        for i, c in enumerate(self.components):
            if c.name == name:
                return i
        raise KeyError(f"no observation component {name!r} in {self.task}; "
                       f"components are {list(self.names)}")

    def space(self) -> spaces.Box:
        """A float32 Box with the layout's bounds."""
        return spaces.Box(self.low, self.high, dtype=np.float32)

    def as_dict(self, observation: np.ndarray) -> dict[str, float]:
        """``observation`` as {name: value}, for logging and debugging."""
        return {n: float(v) for n, v in zip(self.names, observation, strict=True)}

    def table(self) -> str:
        """A Markdown table of the components (for the docs)."""
        rows = ["| index | name | unit | low | high | description |", "|---|---|---|---|---|---|"]
        rows += [f"| {i} | `{c.name}` | {c.unit} | {c.low:g} | {c.high:g} | {c.description} |"
                 for i, c in enumerate(self.components)]
        return "\n".join(rows)


P, H, V, W, D = POSITION_BOUND, HEIGHT_BOUND, SPEED_BOUND, TURN_RATE_BOUND, DISTANCE_BOUND
PI = math.pi

RACING = ObservationLayout("racing", (
    Component("x", -P, 2 * P, "m", "torso x from the start line, track frame"),
    Component("y", -P, P, "m", "torso y from the track's centre line, track frame"),
    Component("z", 0.0, H, "m", "torso centre height"),
    Component("yaw", -PI, PI, "rad", "torso heading from +x"),
    Component("vx", -V, V, "m/s", "filtered velocity along the track"),
    Component("vy", -V, V, "m/s", "filtered velocity across the track"),
    Component("vyaw", -W, W, "rad/s", "filtered turning rate"),
))

DRIBBLE = ObservationLayout("dribble", (
    Component("x", -P, P, "m", "own torso x, attacking frame"),
    Component("y", -P, P, "m", "own torso y, attacking frame"),
    Component("z", 0.0, H, "m", "own torso centre height"),
    Component("yaw", -PI, PI, "rad", "own heading, attacking frame"),
    Component("vx", -V, V, "m/s", "own filtered velocity along x, attacking frame"),
    Component("vy", -V, V, "m/s", "own filtered velocity along y, attacking frame"),
    Component("vyaw", -W, W, "rad/s", "own filtered turning rate"),
    Component("ball_x", -2 * P, 2 * P, "m", "ball relative to self, own body frame, forward"),
    Component("ball_y", -2 * P, 2 * P, "m", "ball relative to self, own body frame, left"),
    Component("opponent_x", -2 * P, 2 * P, "m", "opponent relative to self, own body frame"),
    Component("opponent_y", -2 * P, 2 * P, "m", "opponent relative to self, own body frame"),
    Component("opponent_yaw", -PI, PI, "rad", "opponent heading relative to own heading"),
    Component("ball_opponent_x", -2 * P, 2 * P, "m",
              "ball relative to the opponent, opponent's body frame, forward"),
    Component("ball_opponent_y", -2 * P, 2 * P, "m",
              "ball relative to the opponent, opponent's body frame, left"),
    Component("distance_self_ball", 0.0, D, "m", "own torso to ball, on the ground"),
    Component("distance_opponent_ball", 0.0, D, "m", "opponent's torso to ball, on the ground"),
    Component("distance_self_opponent", 0.0, D, "m", "own torso to opponent's torso"),
))

LAYOUTS = {"racing": RACING, "dribble": DRIBBLE}


def _player_block(prefix: str, who: str) -> tuple[Component, ...]:
    return (Component(f"{prefix}_x", -2 * P, 2 * P, "m", f"{who} relative to self, own body "
                      f"frame"),
            Component(f"{prefix}_y", -2 * P, 2 * P, "m", f"{who} relative to self, own body "
                      f"frame"),
            Component(f"{prefix}_yaw", -PI, PI, "rad", f"{who}'s heading relative to own"),
            Component(f"distance_{prefix}_ball", 0.0, D, "m", f"{who}'s torso to ball"))


def team_dribble_layout(team_size: int) -> ObservationLayout:
    """The observation of a player in a dribble match of two teams of ``team_size``: the 1v1
    observation (:data:`DRIBBLE`) against the opponent nearest the ball, then each teammate
    (``teammate_i``, the team's other players in order) and each opponent (``opponent_j``, the
    other team in order) as its position, heading and distance to the ball. The first
    ``DRIBBLE.size`` components are the 1v1 view (:func:`duel_view`); team size 1 is
    :data:`DRIBBLE` itself."""
    if team_size == 1:
        return DRIBBLE
    blocks = [_player_block(f"teammate_{i}", f"teammate {i}") for i in range(team_size - 1)]
    blocks += [_player_block(f"opponent_{j}", f"opponent {j}") for j in range(team_size)]
    return ObservationLayout("dribble", DRIBBLE.components
                             + tuple(c for block in blocks for c in block))


def duel_view(observation: np.ndarray) -> np.ndarray:
    """The 1v1 dribble observation at the head of a team player's (:func:`team_dribble_layout`):
    what a policy trained 1v1 plays a team match with."""
    return observation[..., :DRIBBLE.size]


def wrap(angle: float) -> float:
    """``angle`` wrapped to [-pi, pi)."""
    return (angle + PI) % (2.0 * PI) - PI


def to_body(dx: float, dy: float, yaw: float) -> tuple[float, float]:
    """A ground vector (dx, dy) of the field frame in the body frame of a robot facing ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return c * dx + s * dy, -s * dx + c * dy
