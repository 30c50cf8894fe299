"""The soccer game: the dribble's players on a pitch with goals (``soccer_marl.world.pitch``).

Blue attacks the goal at +x, red the one at -x; one robot a side, or two teams on the roster
(``team_size``). A goal is the ball wholly over the goal line between the posts and under the
bar (:meth:`~soccer_marl.world.pitch.Pitch.goal`); it ends the episode (``goal`` for the
scoring side, ``conceded`` for the other), as does the time limit (``max_steps``, 60 s by
default), a player's fall, or a player more than ``border`` beyond the field's lines.

The ball leaving the field is handled the simplified way RL soccer tasks do, not by RoboCup's
restarts (docs/departures.md): with ``ball_out: kick_in`` (the default) the task puts it back at
rest ``kick_in_inset`` inside the line where it crossed (a task respawn, counted in the infos
as ``ball_respawns``), and play goes on; with ``ball_out: end`` the episode ends (``ball_out``)
as the dribble's does.

Everything else is the dribble's (:class:`~soccer_marl.tasks.dribble.DribbleTask`): the spawns
around the centre spot, the reward terms (a goal is the dribble's ``dribbled``, a goal against
its ``opponent_dribbled``, ``ball_aim`` aims at the middle of the attacked goal within
``reward.aim_width``), the attacking frame and the falls' causes. The observation adds, in the
player's body frame, both posts of the goal it attacks and of the goal it defends
(:func:`game_layout`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from soccer_marl.skills.kick import SIZE as KICK_SIZE
from soccer_marl.skills.kick import KickSkill
from soccer_marl.tasks.base import Judgement, RenderConfig, Request
from soccer_marl.tasks.dribble import DribbleConfig, DribbleTask
from soccer_marl.tasks.observations import (
    Component,
    ObservationLayout,
    duel_view,
    team_dribble_layout,
    to_body,
)
from soccer_marl.tasks.rewards import DribbleReward
from soccer_marl.walking.kick import KickParams, load_kick_params
from soccer_marl.walking.walker import Walker
from soccer_marl.world.pitch import pitch_named
from soccer_marl.world.scene import SceneSpec
from soccer_marl.world.world import World

#: The game's outcomes by the dribble's names for them.
OUTCOMES = {"dribbled": "goal", "opponent_dribbled": "conceded"}
#: Bound (m) of the game's positions and distances: across the RoboCup field and beyond.
FIELD_BOUND = 40.0
POST_NAMES = ("attacked_post_left", "attacked_post_right", "own_post_left", "own_post_right")
#: Values a game observation has after the dribble's: the goal posts and the kicking flag.
GAME_EXTRA = 2 * len(POST_NAMES) + 1


def game_layout(team_size: int) -> ObservationLayout:
    """A game player's observation: the dribble's (:func:`team_dribble_layout`, its positions
    and distances bounded by :data:`FIELD_BOUND` instead), then the four goal posts in its
    body frame: the left and right posts (as a player attacking that goal sees them) of the
    goal it attacks, then of its own; then whether its kick is under way."""
    b = FIELD_BOUND
    base = tuple(dataclasses.replace(c, low=-b if c.low < 0 else c.low, high=b)
                 if c.unit == "m" and c.name != "z" else c
                 for c in team_dribble_layout(team_size).components)
    posts = tuple(Component(f"{post}_{axis}", -b, b, "m",
                            f"{post.replace('_', ' ')} relative to self, own body frame")
                  for post in POST_NAMES for axis in ("x", "y"))
    kicking = Component("kicking", 0.0, 1.0, "flag",
                        "1 while its kick is under way or waits for the walk to stop")
    return ObservationLayout("game", base + posts + (kicking,))


def game_duel_view(observation: np.ndarray) -> np.ndarray:
    """The 1v1 game observation (:func:`game_layout` of team size 1) within a team player's:
    the dribble's 1v1 view at its head (against the opponent nearest the ball), then the goal
    posts and the kicking flag at its tail: what a policy trained 1v1 plays a team game
    with."""
    o = np.asarray(observation)
    return np.concatenate([duel_view(o), o[..., -GAME_EXTRA:]], axis=-1)


@dataclass(frozen=True)
class GameConfig(DribbleConfig):
    """Game settings; the defaults are ``configs/env/game.yaml``."""

    max_steps: int = 600  # 60 s at 10 Hz
    pitch: str = "1v1"  # soccer_marl.world.pitch.PITCHES: "1v1" (9 x 6 m) or "robocup" (30 x 20)
    border: float = 1.0  # m beyond the field's lines a player may walk before it is out
    ball_out: Literal["kick_in", "end"] = "kick_in"
    kick_in_inset: float = 0.3  # m inside the line where the ball is put back
    kick: str | None = "kick/default.yaml"  # the kick's parameters (None: the code defaults)
    reward: DribbleReward = field(default_factory=lambda: DribbleReward(aim_width=0.6))
    render: RenderConfig = field(default_factory=lambda: RenderConfig(distance=9.0))

    def validate(self) -> None:
        super().validate()
        pitch = pitch_named(self.pitch)
        if not 0 <= self.border <= 10:
            raise ValueError(f"border must be 0-10 m, got {self.border!r}")
        if not 0 < self.kick_in_inset < min(pitch.half_length, pitch.half_width):
            raise ValueError(f"kick_in_inset must be a positive distance inside the "
                             f"{pitch.length:g} x {pitch.width:g} m pitch, got "
                             f"{self.kick_in_inset!r}")


class GameTask(DribbleTask):
    """Blue against red for goals: one robot a side, or two teams (``team_size``)."""

    name = "game"
    layout = game_layout(1)
    action_size = KICK_SIZE  # a walking request, then a kick request beside it
    outcomes = ("goal", "conceded", "ball_out", "fell", "out", "opponent_fell", "opponent_out",
                "teammate_fell", "teammate_out")
    config: GameConfig

    def __init__(self, config: GameConfig | None = None) -> None:
        config = config or GameConfig()
        super().__init__(config)
        self.pitch = pitch_named(config.pitch)
        self.layout = game_layout(config.team_size)
        self._low, self._high = self.layout.low, self.layout.high
        self.attacked_line = self.pitch.half_length
        self.ball_respawns = 0  # this episode's kick-ins

    def scene(self) -> SceneSpec:
        spec = super().scene()
        return SceneSpec(robots=spec.robots, arena="soccer", pitch=self.pitch, ball=spec.ball,
                         render_width=spec.render_width, render_height=spec.render_height)

    def bind(self, world: World, walkers: Sequence[Walker], agents: Sequence[int]) -> None:
        super().bind(world, walkers, agents)
        params = load_kick_params(self.config.kick)
        for walker in walkers:
            walker.engine.kick_params = params

    def begin(self) -> None:
        super().begin()
        self.ball_respawns = 0

    # -- the kick ---------------------------------------------------------------------------
    def skill(self) -> KickSkill:
        """A walking request and a kick request beside it (:mod:`soccer_marl.skills.kick`)."""
        turn = self.walkers[0].engine.kick_params.max_direction if self.walkers else \
            KickParams().max_direction
        return KickSkill(self.config.action_limits, turn)

    def kick(self, robot: int, direction: float) -> None:
        """``robot`` kicks toward ``direction`` with the foot on the ball's side."""
        me = self.trackers[robot]
        bx, by = self._ball
        _, ball_y = to_body(bx - me.x, by - me.y, me.yaw)
        self.walkers[robot].engine.kick("left" if ball_y > 0 else "right", direction)

    def counters(self) -> dict[str, int]:
        return {"ball_respawns": self.ball_respawns}

    # -- the ground -------------------------------------------------------------------------
    def ball_ends(self) -> tuple[float, bool]:
        """(+1 in the goal at +x, -1 in the one at -x, else 0; whether the ball is off the
        field and not in a goal)."""
        assert self.world is not None
        bx, by = self._ball
        bz = float(self.world.data.qpos[self._qball + 2])
        goal = self.pitch.goal((bx, by, bz), self.config.ball.radius)
        return float(goal), not goal and not self.pitch.in_field(bx, by)

    def is_out(self, x: float, y: float, scale: float = 1.0) -> bool:
        p, b = self.pitch, self.config.border
        return abs(x) > (p.half_length + b) * scale or abs(y) > (p.half_width + b) * scale

    # -- per step ---------------------------------------------------------------------------
    def judge(self, robot: int, request: Request, correction: float = 0.0) -> Judgement:
        judgement = super().judge(robot, request, correction)
        outcome = judgement.outcome
        if outcome == "ball_out" and self.config.ball_out == "kick_in":
            outcome = self._later_outcome(robot)
        return judgement._replace(outcome=OUTCOMES.get(outcome, outcome))

    def _later_outcome(self, robot: int) -> str | None:
        """The outcome beyond a ball out (kicked in, play goes on): a fall or an exit."""
        side, self._ball_side = self._ball_side, False
        try:
            return self._outcome(robot, False, False)
        finally:
            self._ball_side = side

    def maintain(self, rng: np.random.Generator) -> list[int]:
        """Kick the ball in where it left the field (``ball_out: kick_in``)."""
        respawned = super().maintain(rng)
        if self._ball_side and self.config.ball_out == "kick_in":
            self._kick_in()
        return respawned

    def _kick_in(self) -> None:
        """The ball at rest ``kick_in_inset`` inside the line it crossed, where it crossed."""
        assert self.world is not None
        p, inset = self.pitch, self.config.kick_in_inset
        bx, by = self._ball
        x = math.copysign(min(abs(bx), p.half_length - inset), bx)
        y = math.copysign(min(abs(by), p.half_width - inset), by)
        self.world.place_ball(x, y)
        self.world.forward()
        self._read_ball()
        self._ball_prev = self._ball
        self._reread()
        self._ball_side = False
        self.ball_respawns += 1

    # -- observations -----------------------------------------------------------------------
    def _observation(self, robot: int) -> tuple[float, ...]:
        me, s = self.trackers[robot], self._signs[robot]
        half = self.pitch.goal_width / 2 + self.pitch.post_radius
        line = self.pitch.half_length
        posts: tuple[float, ...] = ()
        for gx, left in ((s * line, s * half), (-s * line, -s * half)):
            for py in (left, -left):  # left then right, facing the goal from the field
                posts += to_body(gx - me.x, py - me.y, me.yaw)
        kicking = 1.0 if self.walkers[robot].engine.kicking else 0.0
        return super()._observation(robot) + posts + (kicking,)
