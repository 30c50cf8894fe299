"""A hand-coded dribbler that works from the dribble observation alone.

In the spirit of ITAndroids' dribble (which was never released), from the egocentric dribble
observation (``soccer_marl.tasks.observations.DRIBBLE``), each step:

1. *Push direction*: toward the attacked end line (+x of its own frame), bent back toward the
   middle when the ball is near a side line; turned past an opponent that stands close in
   front of the ball (the end line is a whole line: going round the opponent still scores) or
   on the approach point behind it; bent along a line it could not get behind.
2. *Approach*: walk to a point ``behind`` the ball on the push line, facing the way it walks
   while far and the push direction when near; when the ball lies on the way it passes it on
   the near side at ``detour`` (so it never pushes the ball backwards), and an opponent on the
   way at ``pass_clearance``.
3. *Push*: once behind the ball, close to the push line and facing along it, walk through the
   ball, stepping sideways to keep the ball in front of the torso and turning onto the push
   direction; when the ball drifts out of that window it re-aligns (back to 2).
4. *Shield*: with the opponent close, it keeps the ball on its far side from the opponent (its
   body between them) and takes out any motion into the opponent, stepping away instead.
5. *Stay inside*: within ``area_margin`` of a line it never walks farther out (leaving the area
   ends the episode without a dribble).

*Decisions are kept* (:class:`Decisions`, cleared by ``reset()``): the side it pushes round an
opponent in front of the ball, or turns the push away from one behind it, is chosen once, when
the situation arises, and kept until it is over (the opponent farther than ``forget_radius``
from the ball; for one in front, the opponent behind the ball, more than ``keep_cone`` off the
push line on the side it goes, or the side running toward a side line), so an opponent that
stands on the line between the ball and the end line is gone round instead of faced from
alternating sides. A ball that moved more than ``scene_jump`` in one step (a new scene) drops
every decision. (The sides it passes the ball and an opponent on its way to the approach point
need no memory: walking round either makes the chosen side clearer.)

Requests stay where the walking engine is at ease (``benchmarks/README.md``): at most
``max_turn`` rad/s of turning, ``side_speed`` sideways, ``walk_speed`` forward. Parameters:
``configs/policies/scripted.yaml``. The module's geometry helpers (:class:`Scene`,
:func:`walk_to`, :func:`avoid`, :func:`stay_inside`, ...) serve ``policies.blocker`` too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import NamedTuple, Protocol

import numpy as np

from policies.base import Policy
from soccer_marl.config import load
from soccer_marl.tasks.observations import DRIBBLE, wrap
from soccer_marl.world.field import DRIBBLE_AREA, Rect

_I = {name: DRIBBLE.index(name) for name in ("x", "y", "yaw", "ball_x", "ball_y", "opponent_x",
                                              "opponent_y", "distance_self_opponent",
                                              "distance_opponent_ball")}


@dataclass(frozen=True)
class ScriptedConfig:
    """Geometry (m, rad) and gains of the scripted dribbler."""

    behind: float = 0.3  # approach point this far behind the ball
    detour: float = 0.45  # lateral clearance when going around the ball ...
    ball_clearance: float = 0.25  # ... when it lies this close to the way to the approach point
    face_beyond: float = 0.5  # farther from the target than this: face the way it walks
    walk_speed: float = 0.5  # m/s, most forward speed on the way to the approach point
    side_speed: float = 0.15  # m/s, most sideways speed
    position_gain: float = 1.5  # (m/s) per m of position error
    turn_gain: float = 2.0  # (rad/s) per rad of heading error
    max_turn: float = 1.0  # rad/s
    turn_in_place: float = 0.6  # rad of heading error beyond which it turns on the spot
    push_window: float = 0.7  # push while the ball is up to this far ahead ...
    push_width: float = 0.15  # ... and at most this far to the side of the push line ...
    push_heading: float = 0.35  # ... and the heading is within this of the push direction
    push_speed: float = 0.4  # m/s forward while pushing
    push_lateral_gain: float = 2.0  # (m/s) per m of ball offset while pushing
    push_turn_gain: float = 1.5  # (rad/s) per rad of heading error while pushing
    aim_y: float = 1.5  # m: aim the ball at the end line no farther out than this
    aim_clearance: float = 0.0  # m: an opponent ahead of the ball this near the aim line moves
    # the aim to the end of the aimed stretch (+-aim_y) whose line passes it farthest (0: off)
    dodge_radius: float = 1.0  # m: an opponent this close to the ball ...
    dodge_cone: float = 0.7  # rad: ... and this near the push line is pushed around
    dodge_width: float = 0.3  # m: ... or within this of the push line (body and ball)
    max_push_angle: float = 1.0  # rad: most angle of the push direction from +x (but for
    # an opponent behind the ball or a line in the way)
    centred: float = 0.1  # rad: an opponent this near the push line is gone round on the
    # side toward the middle of the field (farther off: on the side away from it)
    keep_cone: float = 0.3  # rad: ... and kept while the opponent stands no farther than this
    # off the push line on the side it goes (farther: it goes round the other side)
    forget_radius: float = 1.5  # m: a side chosen round the opponent is kept until it is
    # this far from the ball (or, for one in front, behind it)
    scene_jump: float = 0.5  # m: the ball this much farther than at the last step is a new
    # scene: every decision is dropped
    shield_radius: float = 0.8  # m: an opponent this close makes it shield the ball ...
    shield_offset: float = 0.05  # m: ... keeping the ball this far to its side away from it
    avoid_radius: float = 0.55  # m torso to torso: take out motion toward an opponent this close
    avoid_gap: float = 0.3  # m torso to torso where all motion toward it stops
    avoid_speed: float = 0.15  # m/s: ... and it steps away from it this fast
    avoid_ball: float = 0.15  # m: ... but it comes as close as the ball is to it plus this
    pass_clearance: float = 0.45  # m: pass an opponent standing on its way this far off
    area_margin: float = 0.2  # m: keep its torso this far inside the area's lines

    def validate(self) -> None:
        """Raise ValueError on a negative or non-finite parameter or inconsistent radii."""
        check_non_negative("scripted dribbler", self)
        if self.avoid_gap >= self.avoid_radius:
            raise ValueError("scripted dribbler avoid_gap must be below avoid_radius")


def check_non_negative(what: str, config: object) -> None:
    """Raise ValueError naming the first field of the dataclass ``config`` that is negative or
    not finite."""
    for f in fields(config):  # type: ignore[arg-type]
        value = getattr(config, f.name)
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{what} {f.name} must be non-negative, got {value}")


def load_scripted_config(path: str | None = "policies/scripted.yaml",
                         **overrides: float) -> ScriptedConfig:
    """The shipped parameters (or the YAML at ``path``; None: code defaults) with overrides."""
    return load(ScriptedConfig, path, **overrides)


def clip(v: float, bound: float) -> float:
    """``v`` clipped into [-bound, bound]."""
    return min(max(v, -bound), bound)


def sign(v: float) -> float:
    """+1 for v >= 0, else -1 (never 0: a side is always chosen)."""
    return 1.0 if v >= 0 else -1.0


def _off_line(start: tuple[float, float], end: tuple[float, float],
              point: tuple[float, float]) -> float:
    """How far ``point`` lies from the segment from ``start`` to ``end`` (m)."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    px, py = point[0] - start[0], point[1] - start[1]
    t = min(max((px * dx + py * dy) / max(dx * dx + dy * dy, 1e-12), 0.0), 1.0)
    return math.hypot(px - t * dx, py - t * dy)


class Gait(Protocol):
    """The walking parameters :func:`walk_to`, :func:`avoid` and :func:`stay_inside` read."""

    face_beyond: float
    walk_speed: float
    side_speed: float
    position_gain: float
    turn_gain: float
    max_turn: float
    turn_in_place: float
    avoid_gap: float
    avoid_speed: float
    area_margin: float


class Scene(NamedTuple):
    """A dribble observation in its attacking frame: own pose, the ball, the opponent."""

    x: float
    y: float
    yaw: float
    bx: float
    by: float
    ox: float
    oy: float

    @classmethod
    def of(cls, o: np.ndarray | Sequence[float]) -> Scene:
        """The scene of the dribble observation ``o`` (an array or a list)."""
        x, y, yaw = o[_I["x"]], o[_I["y"]], o[_I["yaw"]]
        cy, sy = math.cos(yaw), math.sin(yaw)
        fx, fy, gx, gy = o[_I["ball_x"]], o[_I["ball_y"]], o[_I["opponent_x"]], o[_I["opponent_y"]]
        return cls(x, y, yaw, x + cy * fx - sy * fy, y + sy * fx + cy * fy,
                   x + cy * gx - sy * gy, y + sy * gx + cy * gy)

    def to_body(self, dx: float, dy: float) -> tuple[float, float]:
        """A field-frame vector in the body frame."""
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        return cy * dx + sy * dy, -sy * dx + cy * dy


def dribble_observation(observation: np.ndarray, who: str) -> np.ndarray:
    """``observation`` as float64, or ValueError when it is not a dribble observation."""
    o = np.asarray(observation, dtype=np.float64)
    _check_dribble(o, who)
    return o


def dribble_values(observation: np.ndarray, who: str) -> list[float]:
    """:func:`dribble_observation` as Python floats (the same numbers; an environment's
    float32 array is read without a float64 copy)."""
    o = observation if type(observation) is np.ndarray and observation.dtype.kind == "f" \
        else np.asarray(observation, dtype=np.float64)
    _check_dribble(o, who)
    return o.tolist()  # type: ignore[no-any-return]


def _check_dribble(o: np.ndarray, who: str) -> None:
    if o.shape != (DRIBBLE.size,):
        raise ValueError(f"{who} needs a dribble observation of shape ({DRIBBLE.size},), got "
                         f"{o.shape}")


def blocking(s: Scene, target: tuple[float, float], px: float, py: float, clearance: float
             ) -> tuple[float, float] | None:
    """Whether the point (px, py) lies within ``clearance`` of the straight walk from the robot
    to ``target``: None if not, else the unit vector from the walk toward the point (to the
    left of the walk when the point is on it)."""
    dx, dy = target[0] - s.x, target[1] - s.y
    qx, qy = px - s.x, py - s.y
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return None
    t = (qx * dx + qy * dy) / length2
    ex, ey = qx - t * dx, qy - t * dy
    offset = math.hypot(ex, ey)
    if not 0.0 < t < 1.0 or offset >= clearance:
        return None
    if offset < 1e-6:
        length = math.sqrt(length2)
        return -dy / length, dx / length
    return ex / offset, ey / offset


def walk_to(s: Scene, target: tuple[float, float], facing: float, c: Gait) -> list[float]:
    """The request that walks to ``target``: facing the way while farther than
    ``c.face_beyond``, facing ``facing`` (rad, attacking frame) when near."""
    dx, dy = target[0] - s.x, target[1] - s.y
    heading = math.atan2(dy, dx) if math.hypot(dx, dy) > c.face_beyond else facing
    error = wrap(heading - s.yaw)
    turn = clip(c.turn_gain * error, c.max_turn)
    if abs(error) > c.turn_in_place:  # facing away: turn on the spot first
        return [0.0, 0.0, turn]
    ex, ey = s.to_body(dx, dy)
    return [min(max(c.position_gain * ex, -c.side_speed), c.walk_speed),
            clip(c.position_gain * ey, c.side_speed), turn]


def avoid(action: list[float], opp_fx: float, opp_fy: float, reach: float, c: Gait
          ) -> list[float]:
    """``action`` with its motion toward an opponent (body frame ``opp_fx``, ``opp_fy``) closer
    than ``reach`` taken out, and a step away; all of it at ``c.avoid_gap``."""
    d = math.hypot(opp_fx, opp_fy)
    if d >= reach or d == 0.0:
        return action
    nx, ny = opp_fx / d, opp_fy / d  # toward the opponent, body frame
    near = min(1.0, (reach - d) / (reach - c.avoid_gap))  # 0 .. 1
    toward = max(0.0, action[0] * nx + action[1] * ny)
    ux = action[0] - near * (toward + c.avoid_speed) * nx
    uy = action[1] - near * (toward + c.avoid_speed) * ny
    return [min(ux, c.walk_speed), clip(uy, c.side_speed), action[2]]


def inside(x: float, y: float, margin: float, area: Rect = DRIBBLE_AREA) -> tuple[float, float]:
    """(x, y) moved at least ``margin`` inside ``area`` (the dribble area by default)."""
    a = area
    return (min(max(x, a.x_min + margin), a.x_max - margin),
            min(max(y, a.y_min + margin), a.y_max - margin))


def stay_inside(action: list[float], s: Scene, c: Gait, area: Rect = DRIBBLE_AREA
                ) -> list[float]:
    """``action`` without the part of its walk that would take it farther out when it is
    within ``c.area_margin`` of a line of ``area`` (leaving the area ends the episode)."""
    cy, sy = math.cos(s.yaw), math.sin(s.yaw)
    vx, vy = cy * action[0] - sy * action[1], sy * action[0] + cy * action[1]
    ix, iy = inside(s.x, s.y, c.area_margin, area)  # differs from (x, y) only in the margin
    outward_x, outward_y = (ix - s.x) * vx < 0, (iy - s.y) * vy < 0
    if not (outward_x or outward_y):
        return action
    vx, vy = (0.0 if outward_x else vx), (0.0 if outward_y else vy)
    ux, uy = cy * vx + sy * vy, -sy * vx + cy * vy
    # the projection can lengthen a body-frame component: scale it back
    scale = min(1.0, c.walk_speed / ux if ux > c.walk_speed else 1.0,
                c.side_speed / abs(uy) if abs(uy) > c.side_speed else 1.0)
    return [scale * ux, scale * uy, action[2]]


@dataclass
class Decisions:
    """The sides (+1: turned counter-clockwise, -1: clockwise) a dribbler has chosen for its
    push, each kept until the situation that asked for it is over; None: nothing decided."""

    dodge: float | None = None  # push past an opponent in front of the ball on this side
    behind: float | None = None  # turn the push this way from an opponent behind the ball
    aim: float | None = None  # aim past an opponent ahead of the ball on this side
    ball: tuple[float, float] | None = None  # the ball at the last step

    def clear(self) -> None:
        """Forget every decision."""
        self.dodge = self.behind = self.aim = self.ball = None

    def keep(self, name: str, fresh: float) -> float:
        """The side decided for ``name``, deciding ``fresh`` when there is none yet."""
        if getattr(self, name) is None:
            setattr(self, name, fresh)
        return getattr(self, name)


class ScriptedDribbler(Policy):
    """Approach behind the ball, face the push direction, push through it (physical units);
    sides once chosen are kept (:class:`Decisions`) until ``reset()``. ``area`` is where it
    plays in its attacking frame, the line it attacks at ``area.x_max`` (the dribble area by
    default; the game's player passes the pitch's field)."""

    def __init__(self, config: ScriptedConfig | None = None, area: Rect = DRIBBLE_AREA) -> None:
        self.config = config or load_scripted_config()
        self.config.validate()
        self.area = area
        self.decisions = Decisions()
        self._rows: list[Decisions] = []  # one per row of act_batch: one per environment

    def reset(self) -> None:
        """Forget the decisions (of act and of every act_batch row)."""
        self.decisions.clear()
        self._rows = []

    def act(self, observation: np.ndarray) -> np.ndarray:
        return self._act(observation, self.decisions)

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        """One action per row, each row one environment with its own decisions (kept from
        call to call while the batch size stays the same)."""
        observations = np.asarray(observations)
        if observations.ndim != 2:
            raise ValueError(f"act_batch expects observations[N, d], got shape "
                             f"{observations.shape}")
        if len(self._rows) != len(observations):
            self._rows = [Decisions() for _ in observations]
        if len(observations) == 0:
            return np.zeros((0, 3), dtype=np.float32)
        return np.stack([self._act(o, d) for o, d in zip(observations, self._rows, strict=True)])

    def _act(self, observation: np.ndarray, decisions: Decisions) -> np.ndarray:
        c = self.config
        # as Python floats: the same numbers, without numpy's per-operation cost on scalars
        o = dribble_values(observation, "ScriptedDribbler")
        s = Scene.of(o)
        if decisions.ball is not None and math.hypot(s.bx - decisions.ball[0],
                                                     s.by - decisions.ball[1]) > c.scene_jump:
            decisions.clear()  # not the scene the decisions were made in
        decisions.ball = (s.bx, s.by)
        theta = self.push_direction((s.bx, s.by), (s.x, s.y), (s.ox, s.oy), decisions)
        ct, st = math.cos(theta), math.sin(theta)
        # own position relative to the ball in the push frame (u along the push, v left)
        pu = ct * (s.x - s.bx) + st * (s.y - s.by)
        pv = -st * (s.x - s.bx) + ct * (s.y - s.by)
        heading_error = wrap(theta - s.yaw)
        ball_fx, ball_fy = o[_I["ball_x"]], o[_I["ball_y"]]
        if -c.push_window < pu < 0.0 and abs(pv) < c.push_width \
                and abs(heading_error) < c.push_heading and ball_fx > 0.0:
            keep = 0.0  # shield: the ball on the side away from a close opponent
            if o[_I["distance_self_opponent"]] < c.shield_radius:
                keep = -sign(o[_I["opponent_y"]]) * c.shield_offset
            action = [c.push_speed, clip(c.push_lateral_gain * (ball_fy - keep), c.side_speed),
                      clip(c.push_turn_gain * heading_error, c.max_turn)]
        else:
            target = inside(s.bx - ct * c.behind, s.by - st * c.behind, c.area_margin, self.area)
            if blocking(s, target, s.bx, s.by, c.ball_clearance) is not None:
                tv = c.detour * sign(pv)  # the ball is in the way: pass it on the near side
                target = inside(s.bx - ct * c.behind - st * tv, s.by - st * c.behind + ct * tv,
                                c.area_margin, self.area)
            action = walk_to(s, self._around_opponent(s, target), theta, c)
        # keep away from the opponent, but less so when the ball lies at its feet
        reach = min(max(o[_I["distance_opponent_ball"]] + c.avoid_ball, c.avoid_gap + 0.05),
                    c.avoid_radius)
        action = avoid(action, o[_I["opponent_x"]], o[_I["opponent_y"]], reach, c)
        return np.array(stay_inside(action, s, c, self.area), dtype=np.float32)

    def push_direction(self, ball: tuple[float, float], own: tuple[float, float],
                       opponent: tuple[float, float], decisions: Decisions | None = None
                       ) -> float:
        """The direction (rad, attacking frame) to push the ball at ``ball`` in; the sides
        round the opponent come from ``decisions`` when it holds them (and are recorded in
        it), else they are decided afresh."""
        c = self.config
        decisions = decisions if decisions is not None else Decisions()
        bx, by = ball
        target_y = min(max(by, -c.aim_y), c.aim_y)
        if c.aim_clearance > 0.0:
            target_y = self.open_aim(ball, target_y, opponent, decisions)
        theta = math.atan2(target_y - by, max(self.area.x_max - bx, 0.5))
        ox, oy = opponent[0] - bx, opponent[1] - by
        distance, bearing = math.hypot(ox, oy), math.atan2(oy, ox)
        if distance > c.forget_radius:
            decisions.dodge = decisions.behind = None
        toward_side = sign(own[1] - by)  # when the opponent is right on a line: this side
        # the opponent in front of the ball, near the push line: push past it, the wider the
        # nearer the opponent is to the ball (up to straight away from it)
        front = max(c.dodge_cone, math.asin(min(1.0, c.dodge_width / max(distance, 1e-6))))
        off = wrap(bearing - theta)
        if decisions.dodge is not None and (
                abs(off) > 0.5 * math.pi  # behind the ball now
                or (abs(by) > c.aim_y and decisions.dodge == sign(by))  # the side runs out
                or (abs(off) > c.keep_cone and decisions.dodge == sign(off))):  # it went there
            decisions.dodge = None
        if distance < c.dodge_radius and abs(off) < front:
            middle = -sign(by) if abs(by) > 0.05 else toward_side
            side = decisions.keep("dodge", -sign(off) if abs(off) > c.centred else middle)
            theta = wrap(bearing + side * front)
        theta = clip(theta, c.max_push_angle)
        # the opponent behind the ball: turn the push until the approach point lies at least
        # avoid_radius from the opponent (law of cosines in the ball-opponent-point triangle),
        # but never so far that it would push into the opponent
        r, reach = c.behind, c.avoid_radius
        if distance < r + reach:
            k = (reach * reach - r * r - distance * distance) / (2.0 * r * max(distance, 1e-6))
            cone = min(math.pi - math.acos(min(max(k, -1.0), 1.0)), math.pi - front)
            off = wrap(bearing - theta - math.pi)
            if abs(off) < cone:
                side = decisions.keep("behind", -sign(off) if abs(off) > 0.05 else -toward_side)
                theta = wrap(bearing - math.pi + side * cone)
        return self._reachable(theta, bx, by)

    def open_aim(self, ball: tuple[float, float], target_y: float,
                 opponent: tuple[float, float], decisions: Decisions) -> float:
        """``target_y``, or the end of the aimed stretch of the end line (+-``aim_y``) on the
        side whose line from the ball passes the opponent farther, while the opponent stands
        ahead of the ball within ``aim_clearance`` of the line to ``target_y`` (a keeper in
        the goal's mouth); the side is kept (``decisions.aim``) while it stands there."""
        c, x_end = self.config, self.area.x_max
        bx, by = ball
        if not bx < opponent[0] <= x_end \
                or _off_line(ball, (x_end, target_y), opponent) >= c.aim_clearance:
            decisions.aim = None
            return target_y
        fresh = 1.0 if (_off_line(ball, (x_end, c.aim_y), opponent)
                        >= _off_line(ball, (x_end, -c.aim_y), opponent)) else -1.0
        return decisions.keep("aim", fresh) * c.aim_y

    def _reachable(self, theta: float, bx: float, by: float) -> float:
        """``theta`` bent so that the approach point behind the ball lies inside the area:
        along a side line rather than toward the middle, across its own end line rather
        than toward it."""
        c, a = self.config, self.area
        m, r = c.area_margin, c.behind
        sin_lo, sin_hi = min(0.0, (by - a.y_max + m) / r), max(0.0, (by - a.y_min - m) / r)
        cos_hi = max(0.0, (bx - a.x_min - m) / r)
        s = min(max(math.sin(theta), sin_lo), sin_hi)
        co = math.sqrt(max(0.0, 1.0 - s * s))
        if co > cos_hi:
            co = cos_hi
            s = math.copysign(math.sqrt(1.0 - co * co), s if s != 0.0 else -by)
            s = min(max(s, sin_lo), sin_hi)  # in a corner the side line wins
        return math.atan2(s, co)

    def _around_opponent(self, s: Scene, target: tuple[float, float]) -> tuple[float, float]:
        """``target``, or a waypoint beside the opponent when it stands on the way there."""
        c = self.config
        across = blocking(s, target, s.ox, s.oy, c.pass_clearance)
        if across is None:
            return target
        ex, ey = across
        return inside(s.ox - ex * c.pass_clearance, s.oy - ey * c.pass_clearance,
                      c.area_margin, self.area)
