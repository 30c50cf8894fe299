"""A goalkeeper that only keeps its place: the game curriculum's "frozen keeper".

From the kick-off it walks to ``depth`` in front of the middle of its own goal line, turns to
face the other goal, and stands there for the rest of the game, whatever the ball does. It
blocks shots and dribbles at the goal's middle with its body, and nothing else. It reads the
game observation's 1v1 view (``soccer_marl.tasks.game``), in its attacking frame, so it keeps
either goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from policies.base import Policy
from policies.game_player import walk_action
from policies.scripted import Scene, dribble_observation, load_scripted_config, walk_to
from soccer_marl.tasks.observations import duel_view
from soccer_marl.world.pitch import Pitch, pitch_named


@dataclass(frozen=True)
class KeeperConfig:
    """Where the keeper stands (m) and how near it must be to stop walking (m, rad)."""

    depth: float = 0.3  # in front of the own goal line, on the goal's middle
    tolerance: float = 0.1
    heading_tolerance: float = 0.2


class Keeper(Policy):
    """Walk to the own goal's mouth, face the field, stand (physical units; the game's
    five-value actions, never a kick)."""

    def __init__(self, config: KeeperConfig | None = None, pitch: str | Pitch = "1v1") -> None:
        self.config = config or KeeperConfig()
        self.pitch = pitch_named(pitch) if isinstance(pitch, str) else pitch
        if not 0 < self.config.depth < self.pitch.half_length:
            raise ValueError(f"keeper depth must lie inside the field's half (0 to "
                             f"{self.pitch.half_length:g} m), got {self.config.depth}")
        self.gait = load_scripted_config()
        self.placed = False

    def reset(self) -> None:
        self.placed = False

    def act(self, observation: np.ndarray) -> np.ndarray:
        stand = walk_action([0.0, 0.0, 0.0])
        if self.placed:
            return stand
        s = Scene.of(dribble_observation(duel_view(np.asarray(observation)), "Keeper"))
        c = self.config
        target = (-self.pitch.half_length + c.depth, 0.0)
        if (math.hypot(target[0] - s.x, target[1] - s.y) < c.tolerance
                and abs(math.remainder(s.yaw, math.tau)) < c.heading_tolerance):
            self.placed = True  # in its place: from now on it stands
            return stand
        return walk_action(walk_to(s, target, 0.0, self.gait))
