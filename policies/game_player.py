"""A hand-coded player for the soccer game (``soccer_marl.tasks.game``), from its observation.

Each step it either attacks or falls back:

* *Attack*: the scripted dribbler (:class:`policies.scripted.ScriptedDribbler`) on the pitch's
  field, its push aimed at the attacked goal's mouth (``aim_margin`` inside the posts) instead
  of a whole end line: it goes to the ball, gets behind it and pushes it toward the goal,
  round an opponent in front of it.
* *Kick*: with the attacked goal's middle within ``kick_range`` of the ball, the robot facing
  it within ``kick_aim`` and the ball ahead within ``setup_reach``, it sets up the kick: it
  walks slowly (at most ``setup_speed``) to the spot that puts the ball ``kick_ahead`` in front
  of the foot on the ball's side, turning to the goal. Standing there (its filtered speed under
  ``still_speed``, the spot within ``kick_tolerance``), it kicks (``soccer_marl.skills.kick``:
  the engine's kick swings through the ball from standing, ``soccer_marl.walking.kick``), and
  stands while the kick is under way.
* *Fall back*: while the opponent has the ball (within ``possession`` of it and closer to it
  than this player by ``lead``), it walks to the point ``guard_distance`` from the ball on the
  line from the ball to the middle of its own goal, facing the ball: between the ball and the
  goal it defends.

* *Support* (teams): while a teammate is nearer the ball than this player by more than
  ``lead``, it leaves the ball to it and stands ``support_distance`` from the ball toward the
  middle of its own goal, facing the ball, ``support_offset`` to the side away from the
  teammate: a team of two does not crowd the ball.

It reads the game observation's first block (the dribble's 1v1 view, in its attacking frame),
its teammates' blocks (teams) and its ``kicking`` flag (the last value), so it plays either
side and any team size. Its actions are the game's (ux, uy, utheta, kick, direction).
Parameters: :class:`PlayerConfig`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from policies.base import Policy
from policies.scripted import (
    Scene,
    ScriptedDribbler,
    avoid,
    check_non_negative,
    clip,
    dribble_observation,
    load_scripted_config,
    stay_inside,
    walk_to,
)
from soccer_marl.tasks.game import GAME_EXTRA
from soccer_marl.tasks.observations import DRIBBLE, duel_view
from soccer_marl.world.field import Rect
from soccer_marl.world.pitch import Pitch, pitch_named

_OPPONENT_BALL = DRIBBLE.index("distance_opponent_ball")
_SELF_BALL = DRIBBLE.index("distance_self_ball")
_BALL_X, _BALL_Y = DRIBBLE.index("ball_x"), DRIBBLE.index("ball_y")


def _nearest_teammate(observation: np.ndarray) -> tuple[float, float, float] | None:
    """The teammate nearest the ball in a team game's observation (body-frame x, y and its
    distance to the ball), or None in 1v1. A game observation is the dribble's team layout,
    8 goal-post values and the kicking flag (``soccer_marl.tasks.game.game_layout``)."""
    size = len(observation) - GAME_EXTRA
    if size == DRIBBLE.size:
        return None
    team = (size - DRIBBLE.size + 4) // 8  # 4 values for each other player: 2n - 1 of them
    blocks = [observation[DRIBBLE.size + 4 * i:DRIBBLE.size + 4 * i + 4] for i in range(team - 1)]
    x, y, _, d = min(blocks, key=lambda b: b[3])
    return float(x), float(y), float(d)


#: The kick value of an action that does not kick: as far below the threshold (0) as the
#: action's range allows, so that a residual learner's correction on top of it kicks only when
#: it means to (``policies.residual``).
NO_KICK = -1.0


def walk_action(request: np.ndarray | list[float]) -> np.ndarray:
    """A walking request as the game's action: no kick."""
    return np.concatenate([np.asarray(request, dtype=np.float32),
                           np.array([NO_KICK, 0.0], dtype=np.float32)])


@dataclass(frozen=True)
class PlayerConfig:
    """The scripted game player's settings (m)."""

    aim_margin: float = 0.35  # aim the ball this far inside the posts
    possession: float = 0.45  # the opponent this close to the ball ...
    lead: float = 0.2  # ... and this much closer to it than the player has it
    guard_distance: float = 1.0  # fall back to this far from the ball toward the own goal
    kick_range: float = 2.5  # kick when the goal's middle is this close to the ball ...
    kick_aim: float = 0.25  # rad: ... the robot faces it within this ...
    setup_reach: float = 0.6  # ... and the ball at most this far ahead, within setup_side ...
    setup_side: float = 0.35  # ... of the torso's line: set the kick up
    setup_speed: float = 0.12  # m/s: the set-up's fastest walk
    kick_ahead: float = 0.14  # the ball this far ahead of the torso for the kick ...
    kick_foot: float = 0.055  # ... and this far to its side, in front of the kicking foot ...
    kick_tolerance: float = 0.025  # ... within this ...
    still_speed: float = 0.05  # m/s: ... standing this still
    support_distance: float = 1.5  # a supporting player stands this far from the ball ...
    support_offset: float = 0.8  # ... this far to the side away from the teammate on it
    aim_clearance: float = 0.0  # an opponent ahead of the ball this near the aim line: aim
    # past it at the mouth's open side (the dribbler's aim_clearance; 0: off, the striker: on)

    def validate(self, pitch: Pitch) -> None:
        check_non_negative("scripted player", self)
        if self.aim_margin >= pitch.goal_width / 2:
            raise ValueError(f"scripted player aim_margin must be below half the goal's width "
                             f"({pitch.goal_width / 2:g} m), got {self.aim_margin}")


class ScriptedPlayer(Policy):
    """Attack the goal with the scripted dribbler; fall back between the ball and the own goal
    while the opponent has the ball; in teams, leave the ball to a nearer teammate (physical
    units)."""

    #: it reads a team game's whole observation (``policies.base.team_player``)
    team_observation = True

    def __init__(self, config: PlayerConfig | None = None, pitch: str | Pitch = "1v1") -> None:
        self.pitch = pitch_named(pitch) if isinstance(pitch, str) else pitch
        self.config = config or PlayerConfig()
        self.config.validate(self.pitch)
        p = self.pitch
        field = Rect(-p.half_length, p.half_length, -p.half_width, p.half_width)
        aim = p.goal_width / 2 - self.config.aim_margin
        self.dribbler = ScriptedDribbler(
            load_scripted_config(aim_y=aim, aim_clearance=self.config.aim_clearance), area=field)

    def reset(self) -> None:
        self.dribbler.reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        full = np.asarray(observation)
        o = dribble_observation(duel_view(full), "ScriptedPlayer")
        if full[-1] > 0.5:  # its kick is under way: stand
            return walk_action(np.zeros(3, dtype=np.float32))
        c = self.config
        mate = _nearest_teammate(full)
        if mate is not None and mate[2] + c.lead < o[_SELF_BALL]:
            return walk_action(self._support(o, mate))
        theirs = o[_OPPONENT_BALL]
        if theirs < c.possession and theirs + c.lead < o[_SELF_BALL]:
            return walk_action(self._fall_back(o))
        if self._lined_up(o):
            return self._set_up(o)
        return walk_action(self.dribbler.act(o))

    def _aim_error(self, s: Scene) -> float:
        """The bearing from the robot's heading (rad) of the attacked goal's middle, or (with
        ``aim_clearance``) of the mouth's open side when the opponent stands near the line to
        the middle (:meth:`~policies.scripted.ScriptedDribbler.open_aim`)."""
        gy = 0.0
        if self.config.aim_clearance > 0.0:
            gy = self.dribbler.open_aim((s.bx, s.by), 0.0, (s.ox, s.oy),
                                        self.dribbler.decisions)
        return math.remainder(math.atan2(gy - s.by, self.pitch.half_length - s.bx) - s.yaw,
                              math.tau)

    def _lined_up(self, o: np.ndarray) -> bool:
        """The ball ahead within the set-up's reach, the goal in range and faced."""
        c, s = self.config, Scene.of(o)
        fx, fy = o[_BALL_X], o[_BALL_Y]
        if not (0.0 < fx < c.setup_reach and abs(fy) < c.setup_side):
            return False
        if math.hypot(self.pitch.half_length - s.bx, s.by) > c.kick_range:
            return False
        return abs(self._aim_error(s)) < c.kick_aim

    def _set_up(self, o: np.ndarray) -> np.ndarray:
        """Walk slowly to the kick's spot behind the ball, facing the goal; kick standing
        there."""
        c, s = self.config, Scene.of(o)
        ex = o[_BALL_X] - c.kick_ahead
        ey = o[_BALL_Y] - math.copysign(c.kick_foot, o[_BALL_Y])
        still = math.hypot(o[DRIBBLE.index("vx")], o[DRIBBLE.index("vy")]) < c.still_speed
        if max(abs(ex), abs(ey)) < c.kick_tolerance and still:
            return np.array([0.0, 0.0, 0.0, 1.0, 0.0], dtype=np.float32)
        speed = c.setup_speed
        return walk_action([clip(2.0 * ex, speed), clip(2.0 * ey, speed),
                            clip(1.5 * self._aim_error(s), 0.5)])

    def _fall_back(self, o: np.ndarray) -> np.ndarray:
        """Walk between the ball and the middle of the own goal, facing the ball."""
        return self._guard(o, self.config.guard_distance, 0.0)

    def _support(self, o: np.ndarray, mate: tuple[float, float, float]) -> np.ndarray:
        """Stand off the ball toward the own goal, to the side away from the teammate on it."""
        s = Scene.of(o)
        # the teammate in the attacking frame: its body-frame position turned by the own yaw
        my = s.y + math.sin(s.yaw) * mate[0] + math.cos(s.yaw) * mate[1]
        side = 1.0 if my < s.by else -1.0
        return self._guard(o, self.config.support_distance, side * self.config.support_offset)

    def _guard(self, o: np.ndarray, distance: float, offset: float) -> np.ndarray:
        """Walk to ``distance`` from the ball toward the middle of the own goal, ``offset``
        to the left of that line (attacking frame), facing the ball."""
        s, d = Scene.of(o), self.dribbler.config
        gx, gy = -self.pitch.half_length, 0.0  # the own goal, attacking frame
        dx, dy = gx - s.bx, gy - s.by
        length = max(math.hypot(dx, dy), 1e-6)
        step = min(distance, length)
        ux, uy = dx / length, dy / length
        target = (s.bx + step * ux + offset * uy, s.by + step * uy - offset * ux)
        facing = math.atan2(s.by - target[1], s.bx - target[0])
        action = walk_to(s, target, facing, d)
        opp_x, opp_y = o[DRIBBLE.index("opponent_x")], o[DRIBBLE.index("opponent_y")]
        action = avoid(action, opp_x, opp_y, d.avoid_radius, d)
        return np.array(stay_inside(action, s, d, self.dribbler.area), dtype=np.float32)


#: The striker's clearance (m): a keeper standing on the line from the ball to the goal's
#: middle, or within this of it, sends the push to the mouth's open side.
STRIKER_CLEARANCE = 0.5


def striker(pitch: str | Pitch = "1v1") -> ScriptedPlayer:
    """The scripted player aiming past an opponent that stands ahead of the ball near its
    aim line (a keeper in the goal's mouth), at the open side of the mouth."""
    return ScriptedPlayer(PlayerConfig(aim_clearance=STRIKER_CLEARANCE), pitch)
