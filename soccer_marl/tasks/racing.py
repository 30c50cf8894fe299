"""The humanoid racing task (the paper's section 5.1): one Nao runs the 18 x 4 m track.

The robot starts at the centre of the start line (x = 0, y = 0) facing +x, settles for the
configured cycles and then has ``max_steps`` policy steps to cross the finish line (x = 18 m)
without falling or leaving the track (|y| > 2 m, or more than ``start_margin`` behind the start).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from soccer_marl.tasks.base import Judgement, RenderConfig, Request, Task, TaskConfig
from soccer_marl.tasks.observations import RACING
from soccer_marl.tasks.rewards import RACING_TERMS, RacingReward, racing_terms, weigh
from soccer_marl.world.field import RACING_TRACK
from soccer_marl.world.scene import RobotSpec, SceneSpec


@dataclass(frozen=True)
class RacingConfig(TaskConfig):
    """Racing settings; the defaults are ``configs/env/racing.yaml``."""

    max_steps: int = 400  # 40 s at 10 Hz: the released code's 2000 cycles
    start_margin: float = 0.5  # m behind the start line that still counts as on the track
    reward: RacingReward = field(default_factory=RacingReward)
    render: RenderConfig = field(default_factory=lambda: RenderConfig(distance=4.0,
                                                                      azimuth=135.0))

    def validate(self) -> None:
        super().validate()
        if self.start_margin < 0:
            raise ValueError("start_margin must be non-negative")


class RacingTask(Task):
    """One robot, the track, no ball."""

    name = "racing"
    robot_names = ("racer",)
    layout = RACING
    outcomes = ("finished", "fell", "left_track")
    terms = RACING_TERMS
    config: RacingConfig

    def __init__(self, config: RacingConfig | None = None) -> None:
        super().__init__(config or RacingConfig())
        self.finished = self.left_track = self.fell = False

    def scene(self) -> SceneSpec:
        r = self.config.render
        return SceneSpec(robots=(RobotSpec("racer", colour="blue"),), arena="racing", ball=None,
                         render_width=r.width, render_height=r.height)

    def place(self, rng: np.random.Generator, scales: tuple[float, float],
              match: bool = False) -> None:
        self.walkers[0].place(RACING_TRACK.x_min, 0.0, 0.0)

    def begin(self) -> None:
        super().begin()
        self.finished = self.left_track = self.fell = False

    def update(self) -> None:
        super().update()
        t = self.trackers[0]
        track = RACING_TRACK
        self.finished = t.x >= track.x_max
        self.left_track = (t.y < track.y_min or t.y > track.y_max
                           or t.x < track.x_min - self.config.start_margin)
        self.fell = t.fallen

    def observe(self, robot: int) -> np.ndarray:
        t = self.trackers[robot]
        return self._finish((t.x - RACING_TRACK.x_min, t.y, t.z, t.yaw, t.vx, t.vy, t.vyaw))

    def judge(self, robot: int, request: Request, correction: float = 0.0) -> Judgement:
        t = self.trackers[robot]
        raw = racing_terms(t.vx, t.vy, t.vyaw, t.y, request, self.finished, self.left_track,
                           self.fell, self.config.reward, correction)
        reward, weighted = weigh(raw, self.config.reward.weights)
        outcome = None
        if self.finished:
            outcome = "finished"
        elif self.fell:
            outcome = "fell"
        elif self.left_track:
            outcome = "left_track"
        return Judgement(reward, raw, weighted, outcome)
