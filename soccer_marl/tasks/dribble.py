"""The humanoid dribble task (the paper's section 5.2): two Naos and the ball in the 8 x 6 m area.

"blue" attacks +x, "red" attacks -x. A robot completes a dribble when the ball crosses the end
line it attacks. Everything an agent observes and is rewarded for is in its own attacking frame,
so one policy can play either side.

With ``team_size`` n > 1 two teams of n play (``soccer_marl.tasks.roster``: players
``blue_0`` .. ``red_{n-1}``), every episode a match: a team dribbles when any of its players
gets the ball over the line the team attacks. Each player observes the 1v1 view against the
opponent nearest the ball, then its teammates and opponents
(:func:`~soccer_marl.tasks.observations.team_dribble_layout`), and is rewarded as in 1v1 with
that nearest opponent as "the opponent"; ``knockdown`` counts any opponent put down by
contact. A player's fall or exit ends the episode (``fell`` / ``out`` for it,
``teammate_fell`` / ``teammate_out`` for its team, ``opponent_fell`` / ``opponent_out`` for
the other).

Episode ends (for every agent at once): the ball over an end line (a dribble for that line's
attacker) or a side line (neither); an agent falls or leaves the area. A robot the task drives
itself (an internal opponent) is respawned instead when it falls or leaves ``opponent_area_scale``
times the area, and the episode goes on, except in a *match* (both robots agents, or an episode
placed with ``match=True``, as the curriculum's league stage does): then either robot's fall or
exit ends the episode, as in a head-to-head tournament.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from soccer_marl.tasks.base import Judgement, RenderConfig, Request, Task, TaskConfig
from soccer_marl.tasks.falls import FallCauses
from soccer_marl.tasks.observations import team_dribble_layout, to_body, wrap
from soccer_marl.tasks.rewards import DRIBBLE_TERMS, DribbleReward, dribble_terms, weigh
from soccer_marl.tasks.roster import Roster
from soccer_marl.tasks.spawns import SpawnConfig, check_spawns, spawn_match, spawn_opponent
from soccer_marl.walking.walker import Walker
from soccer_marl.world.ball import BallConfig
from soccer_marl.world.field import DRIBBLE_AREA
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World


@dataclass(frozen=True)
class DribbleConfig(TaskConfig):
    """Dribble settings; the defaults are ``configs/env/dribble.yaml``."""

    max_steps: int = 3000  # 300 s at 10 Hz: the released code's 5000 steps of 3 cycles
    team_size: int = 1  # players per team: 1, the paper's 1v1; 2 or 3, a match of two teams
    reward: DribbleReward = field(default_factory=DribbleReward)
    spawn: SpawnConfig = field(default_factory=SpawnConfig)
    spawn_scale: float = 1.0  # the learner's spawn scale c when no curriculum is given
    opponent_spawn_scale: float = 1.0  # the opponent's spawn scale when no curriculum is given
    respawn_opponent: bool = True  # respawn an internal opponent that fell or left the area
    opponent_area_scale: float = 1.2  # ... that left this many times the area
    advance_curriculum: bool = False  # count this environment's steps on its curriculum
    ball: BallConfig = field(default_factory=BallConfig)
    render: RenderConfig = field(default_factory=lambda: RenderConfig(distance=7.5))

    def validate(self) -> None:
        super().validate()
        if not (self.spawn_scale > 0 and self.opponent_spawn_scale > 0):
            raise ValueError("spawn scales must be positive")
        if self.opponent_area_scale < 1:
            raise ValueError("opponent_area_scale must be >= 1")
        roster = Roster(self.team_size)
        check_spawns(self.spawn, [(self.spawn_scale, self.opponent_spawn_scale)],
                     len(roster.players))


class DribbleTask(Task):
    """Blue against red for the ball: one robot a side, or two teams (``team_size``)."""

    name = "dribble"
    robot_names = Roster(1).names
    contested = True
    layout = team_dribble_layout(1)
    outcomes = ("dribbled", "opponent_dribbled", "ball_out", "fell", "out", "opponent_fell",
                "opponent_out", "teammate_fell", "teammate_out")
    terms = DRIBBLE_TERMS
    config: DribbleConfig
    #: x of the line blue attacks (red's is its negative): the ball aim's target
    attacked_line: float = DRIBBLE_AREA.x_max

    def __init__(self, config: DribbleConfig | None = None) -> None:
        config = config or DribbleConfig()
        #: the teams and their players (world order)
        self.roster = Roster(config.team_size)
        self.robot_names = self.roster.names
        self.layout = team_dribble_layout(config.team_size)
        super().__init__(config)
        n = len(self.robot_names)
        self._signs = self.roster.signs
        self._scales = (self.config.spawn_scale, self.config.opponent_spawn_scale)
        self._ball = self._ball_prev = (0.0, 0.0)
        zeros = (0.0,) * n
        self._d = self._d_prev = zeros  # torso-ball distance of each robot (m)
        self._k = self._k_prev = zeros  # torso to the point behind the ball (m)
        self._c = self._c_prev = zeros  # cosine of the heading from the attacking direction
        self._a = self._a_prev = zeros  # ball to the middle of each robot's attacked line
        self._front = self._front_of(self._d)  # each robot's opponent nearest the ball
        self._ball_end = 0.0  # +1: over the +x end line, -1: over the -x end line
        self._ball_side = False
        self._fell = self._out = (False,) * n
        self._match_asked = False  # the latest place(match=...)
        self._qball = 0
        self._steps = 0  # policy steps this episode (the fall causes' clock)
        self.falls: FallCauses | None = None

    def scene(self) -> SceneSpec:
        r = self.config.render
        robots = tuple(RobotSpec(p.name, colour=p.team, x=-p.sign * 1.0, y=0.6 * p.index,
                                 yaw=0.0 if p.sign > 0 else math.pi)
                       for p in self.roster.players)
        return SceneSpec(robots=robots, arena="dribble", ball=self.config.ball,
                         render_width=r.width, render_height=r.height)

    def bind(self, world: World, walkers: Sequence[Walker], agents: Sequence[int]) -> None:
        super().bind(world, walkers, agents)
        self._qball = world.ball_qpos
        self.falls = FallCauses(world, self.config.action_limits)

    @property
    def match(self) -> bool:
        """Whether this episode is a match (played to a tournament's ends): every robot is an
        agent, the teams have more than one player, or the episode was placed with
        ``match=True``."""
        return (self._match_asked or len(self.agents) == len(self.robot_names)
                or self.roster.team_size > 1)

    @property
    def team_size(self) -> int:
        return self.roster.team_size

    def spawn_scales(self) -> tuple[float, float]:
        return (self.config.spawn_scale, self.config.opponent_spawn_scale)

    @property
    def advances_curriculum(self) -> bool:
        return self.config.advance_curriculum

    # -- resets -----------------------------------------------------------------------------
    def place(self, rng: np.random.Generator, scales: tuple[float, float],
              match: bool = False) -> None:
        """Ball, learner and opponent spawns (every other robot at an opponent's spawn). In a
        match (:attr:`match`) which team's first player takes the learner's spawn is drawn at
        random, and the episode is played to the tournament's ends (:meth:`maintain`,
        :meth:`judge`)."""
        self._scales = scales
        self._match_asked = match
        n = len(self.robot_names)
        ball, poses = spawn_match(rng, self.config.spawn, scales, n)
        if self.match:
            blue_learns = bool(rng.random() < 0.5)
        else:
            blue_learns = not self.agents or self.agents[0] == 0
        learner = self.roster.members("blue" if blue_learns else "red")[0]
        others = iter(poses[1:])
        self.arrange([poses[0] if r == learner else next(others) for r in range(n)], ball)

    def begin(self) -> None:
        super().begin()
        self._read_ball()
        self._ball_prev = self._ball
        self._d_prev = self._d = self._distances()
        self._k_prev, self._c_prev = self._k, self._c = self._aims()
        self._a_prev = self._a = self._ball_aims()
        self._front = self._front_of(self._d)
        self._ball_end, self._ball_side = 0.0, False
        self._fell = self._out = (False,) * len(self.robot_names)
        self._steps = 0
        assert self.falls is not None
        self.falls.reset()

    # -- per step ---------------------------------------------------------------------------
    def _read_ball(self) -> None:
        assert self.world is not None
        q = self.world.data.qpos
        self._ball = (float(q[self._qball]), float(q[self._qball + 1]))

    def _distances(self) -> tuple[float, float]:
        bx, by = self._ball
        return tuple([math.hypot(bx - t.x, by - t.y) for t in self.trackers])  # type: ignore[return-value]

    def _aims(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Each robot's distance to the point ``behind_distance`` behind the ball (away from
        the end line it attacks), and the cosine of its heading from its attacking direction."""
        bx, by = self._ball
        r = self.config.reward.behind_distance
        pairs = list(zip(self._signs, self.trackers, strict=True))
        kick = tuple([math.hypot(bx - s * r - t.x, by - t.y) for s, t in pairs])
        facing = tuple([s * math.cos(t.yaw) for s, t in pairs])
        return kick, facing  # type: ignore[return-value]

    def _ball_aims(self) -> tuple[float, float]:
        """The ball's distance to the middle of the end line each robot attacks (its points
        within ``aim_width`` of y = 0), m."""
        bx, by = self._ball
        w = self.config.reward.aim_width
        dy = max(abs(by) - w, 0.0)
        line = self.attacked_line
        return tuple([math.hypot(line - s * bx, dy) for s in self._signs])  # type: ignore[return-value]

    # -- the ground: where the ball scores and goes out, where a robot is out ------------------
    def ball_ends(self) -> tuple[float, bool]:
        """Where the ball is after the step: (+1 over the +x end line, -1 over the -x one, else
        0; whether it is over a side line)."""
        bx, by = self._ball
        area = DRIBBLE_AREA
        in_x = area.x_min <= bx <= area.x_max
        in_y = area.y_min <= by <= area.y_max
        return (0.0 if in_x or not in_y else (1.0 if bx > area.x_max else -1.0)), not in_y

    def is_out(self, x: float, y: float, scale: float = 1.0) -> bool:
        """Whether a robot at ``(x, y)`` is out of the area (scaled about its centre)."""
        return not DRIBBLE_AREA.contains(x, y, scale)

    def _front_of(self, distances: Sequence[float]) -> tuple[int, ...]:
        """Each robot's opponent nearest the ball (the lowest index among equals)."""
        roster = self.roster
        if roster.team_size == 1:
            return (1, 0)
        nearest = {team: min(roster.members(team), key=lambda r: distances[r])
                   for team in ("blue", "red")}
        return tuple(nearest["red" if p.team == "blue" else "blue"] for p in roster.players)

    def update(self) -> None:
        super().update()
        self._ball_prev = self._ball
        self._read_ball()
        self._d_prev, self._d = self._d, self._distances()
        self._front = self._front_of(self._d)
        (self._k_prev, self._c_prev), (self._k, self._c) = (self._k, self._c), self._aims()
        self._a_prev, self._a = self._a, self._ball_aims()
        self._ball_end, self._ball_side = self.ball_ends()
        self._fell = tuple([t.fallen for t in self.trackers])  # type: ignore[assignment]
        self._out = tuple([self.is_out(t.x, t.y) for t in self.trackers])  # type: ignore[assignment]
        self._steps += 1
        assert self.falls is not None
        self.falls.observe(self._steps, [(t.x, t.y) for t in self.trackers],
                           [w.engine.request for w in self.walkers])

    def fall_cause(self, robot: int) -> str | None:
        """What robot ``robot``'s fall this step is put down to
        (:data:`soccer_marl.tasks.falls.CAUSES`); None when it has not fallen."""
        if not self._fell[robot]:
            return None
        assert self.falls is not None
        return self.falls.cause(robot)

    def judge(self, robot: int, request: Request, correction: float = 0.0) -> Judgement:
        s, other = self._signs[robot], self._front[robot]
        dribbled = self._ball_end == s
        conceded = self._ball_end == -s
        raw = dribble_terms(self._d_prev[robot], self._d[robot], self._d_prev[other],
                            self._d[other], s * (self._ball[0] - self._ball_prev[0]),
                            request[0], dribbled, conceded, self._fell[robot],
                            self.config.reward, (self._k_prev[robot], self._k[robot]),
                            (self._c_prev[robot], self._c[robot]), self._out[robot],
                            self._ball_side, (self._a_prev[robot], self._a[robot]),
                            self.falls is not None and self.falls.touching(robot), request[2],
                            any(self._knocked_down(j) for j in self.roster.opponents(robot)),
                            correction)
        reward, weighted = weigh(raw, self.config.reward.weights)
        return Judgement(reward, raw, weighted, self._outcome(robot, dribbled, conceded))

    def _knocked_down(self, robot: int) -> bool:
        """Whether robot ``robot`` fell this step after contact with the other robot."""
        return (self._fell[robot] and self.falls is not None
                and self.falls.cause(robot) == "opponent")

    def _outcome(self, robot: int, dribbled: bool, conceded: bool) -> str | None:
        if dribbled:
            return "dribbled"
        if conceded:
            return "opponent_dribbled"
        if self._ball_side:
            return "ball_out"
        if self._fell[robot]:
            return "fell"
        if self._out[robot]:
            return "out"
        if self.match:
            mates, others = self.roster.teammates(robot), self.roster.opponents(robot)
            if any(self._fell[j] for j in mates):
                return "teammate_fell"
            if any(self._out[j] for j in mates):
                return "teammate_out"
            if any(self._fell[j] for j in others):
                return "opponent_fell"
            if any(self._out[j] for j in others):
                return "opponent_out"
        return None

    def maintain(self, rng: np.random.Generator) -> list[int]:
        """Respawn each internal robot that fell or left the enlarged area, near the ball and
        facing it, away from the other robot (never in a match)."""
        if not self.config.respawn_opponent or self.match:
            return []
        respawned = []
        for j, t in enumerate(self.trackers):
            if j in self.agents:
                continue
            if t.fallen or self.is_out(t.x, t.y, self.config.opponent_area_scale):
                avoid = [(o.x, o.y) for i, o in enumerate(self.trackers) if i != j]
                pose = spawn_opponent(rng, self._ball, self._scales[1], self.config.spawn,
                                      avoid=avoid)
                self.walkers[j].place(*pose)
                respawned.append(j)
        if respawned:
            assert self.world is not None
            self.world.forward()
            for j in respawned:
                self.trackers[j].reset()
            self._reread()
        return respawned

    def _reread(self) -> None:
        """After a respawn: the distances, fronts and aims from the state now."""
        self._d = self._distances()
        self._front = self._front_of(self._d)
        self._k, self._c = self._aims()
        self._a = self._ball_aims()

    # -- observations -----------------------------------------------------------------------
    def observe(self, robot: int) -> np.ndarray:
        return self._finish(self._observation(robot))

    def _observation(self, robot: int) -> tuple[float, ...]:
        """``robot``'s observation values in the layout's order (unclipped)."""
        front = self._front[robot]
        me, op = self.trackers[robot], self.trackers[front]
        s = self._signs[robot]
        bx, by = self._ball
        ball_x, ball_y = to_body(bx - me.x, by - me.y, me.yaw)
        dx, dy = op.x - me.x, op.y - me.y
        opp_x, opp_y = to_body(dx, dy, me.yaw)
        ball_ox, ball_oy = to_body(bx - op.x, by - op.y, op.yaw)
        yaw = me.yaw if s > 0 else wrap(me.yaw + math.pi)
        duel = (s * me.x, s * me.y, me.z, yaw, s * me.vx, s * me.vy, me.vyaw,
                ball_x, ball_y, opp_x, opp_y, wrap(op.yaw - me.yaw),
                ball_ox, ball_oy, self._d[robot], self._d[front], math.hypot(dx, dy))
        if self.roster.team_size == 1:
            return duel
        others = []
        for j in self.roster.teammates(robot) + self.roster.opponents(robot):
            t = self.trackers[j]
            others += (*to_body(t.x - me.x, t.y - me.y, me.yaw), wrap(t.yaw - me.yaw),
                       self._d[j])
        return duel + tuple(others)

    def state(self) -> np.ndarray:
        """Global state: (x, y, z, yaw) of each robot in world order, then the ball's (x, y);
        field frame."""
        return np.concatenate([super().state(), np.array(self._ball, dtype=np.float32)])

    def focus(self) -> tuple[float, float]:
        xs = [t.x for t in self.trackers] + [self._ball[0]]
        ys = [t.y for t in self.trackers] + [self._ball[1]]
        return sum(xs) / len(xs), sum(ys) / len(ys)
