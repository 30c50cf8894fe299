"""# Soccer MARL: racing and dribble (PettingZoo parallel environments)

| | racing | dribble |
|---|---|---|
| Import | `soccer_marl.parallel_env(task="racing")` | `soccer_marl.parallel_env(task="dribble")` |
| Registered ids | `SoccerMarl/Racing-v0` | `SoccerMarl/Dribble-v0` |
| Actions | continuous, shape (3,) | continuous, shape (3,) |
| Parallel API | yes | yes |
| Agents | `racer` | `blue` (attacks +x), `red` (attacks -x); teams: `blue_0`, ... |
| Observation shape | (7,) | (17,); teams of 2: (29,), of 3: (37,) |
| Policy rate | 10 Hz (5 walking cycles of 20 ms) | 10 Hz |

A RoboCup 3D Nao in MuJoCo, commanded through its omnidirectional walking engine (the paper
"Deep Reinforcement Learning for Humanoid Robot Behaviors"). Full documentation:
``docs/environment.md``.

## Agents
Racing: one agent, ``racer``. Dribble: with ``opponent="external"`` (the default) both robots
are agents and multi-agent code drives them; with an internal opponent (``"frozen"``,
``"scripted"``, ``"curriculum"`` or any object with ``reset()`` and ``act(obs)``) only ``blue``
is in ``agents`` and the environment drives ``red`` from red's own observation. Any
``policies.make_policy`` spec is an internal opponent: ``"blocker"``, ``"random"``, a policy
file, ``"package.module:factory"``. With ``team_size=2`` or ``3`` two teams play
(``blue_0`` .. ``red_{n-1}``): every player an agent, but red's with ``opponent=SPEC`` and
those ``players={name: SPEC}`` names, which the environment drives
(``docs/environment.md#teams``).

## Action space
``Box(-limits, limits, (3,), float32)``: ``(ux, uy, utheta)`` in m/s, m/s, rad/s, limits
(0.9, 0.4, 5.236); ``normalized_actions=True`` gives ``Box(-1, 1)`` scaled by the limits. Each
action is held for ``action_repeat`` walking cycles. Out-of-range values are clipped; a wrong
shape, NaN or infinity raises ValueError.

## Observation space
float32 ``Box`` with finite bounds, clipped into them; names from ``env.observation_names(agent)``
or ``soccer_marl.tasks.observations.RACING`` / ``DRIBBLE``.

* racing: ``x, y, z, yaw, vx, vy, vyaw`` (track frame; velocities differentiated at the policy
  rate, low-pass filtered with alpha 0.5, filter reset each episode);
* dribble, in the agent's attacking frame (+x is where it attacks): own ``x, y, z, yaw, vx, vy,
  vyaw``; ``ball_x, ball_y`` (own body frame); ``opponent_x, opponent_y, opponent_yaw`` (own
  body frame); ``ball_opponent_x, ball_opponent_y`` (opponent's body frame);
  ``distance_self_ball, distance_opponent_ball, distance_self_opponent``.

## Rewards (``configs/env/<task>.yaml``; ``reward.variant`` "paper" or "released")
Racing (eq. 11): ``forward`` 1 x v_x, ``spin_sideways`` -0.005 (v_theta^2 + v_y^2), ``effort``
-0.05 |u|^2, ``lateral_offset`` -0.05 y^2, ``finish`` +50, ``left_track`` -10, ``fell`` -10.
Dribble (eq. 12): ``approach`` 1 (d_sb(t-1) - d_sb(t)), ``proximity`` 0.05 exp(-d_sb),
``opponent_approach`` -1 (d_ob(t-1) - d_ob(t)), ``ball_progress`` 5 dx_ball, ``dribbled`` +10,
``opponent_dribbled`` -10, ``fell`` -1, ``backward`` 0 (released: 0.1 min(ux, 0)).
``infos[agent]["reward/<term>"]`` holds each weighted term (``reward_raw/<term>`` the raw
value); the reward is the sum of the weighted terms.

## Episode end
Terminations: racing: finish line, fall, leaving the track; dribble: the ball over an end line
(a dribble for its attacker) or a side line, an agent's fall or leaving the area (the episode
ends for every agent). Truncation: ``max_steps`` (racing 400 = 40 s, dribble 3000 = 300 s). An
internal opponent that falls or leaves 1.2 x the area is respawned.

## Infos
Flat and numeric, the same keys at reset and at every step (``soccer_marl.envs.infos``):
``outcome`` (an int code, 0 until the episode ends; ``outcome_name(code)``, ``OUTCOMES``),
running ``episode_steps``, ``episode_seconds``, ``episode_return``, ``reward/<term>``,
``reward_raw/<term>``, ``episode_reward/<term>``; dribble: ``opponent_respawns``,
``spawn_scale``, ``opponent_spawn_scale``, ``curriculum/steps``, ``curriculum/spawn_level``,
``curriculum/opponent_level`` (-1 without a curriculum), ``opponent_id`` (the id the opponent
was given with, -1 for none), ``opponent_draw`` (at the curriculum's mixture stage the index of
the drawn opponent in ``curriculum.mixture_names``, else -1), ``fall_cause`` (at the end of an
episode the agent fell in, the code of its cause, ``soccer_marl.tasks.falls``; else 0).
``env.opponent_label`` names what plays red.

## Arguments
``task`` ("racing" | "dribble"), ``opponent`` (see Agents), ``curriculum``
(:class:`soccer_marl.curriculum.Curriculum` or its dict), ``league_opponent`` (what the
curriculum's league stage plays until ``set_opponent(..., league=True)``), ``render_mode``
(None, "rgb_array", "human"), ``config_path`` (YAML, default ``env/<task>.yaml``) and any
key of the task's config (``RacingConfig`` / ``DribbleConfig``) as a keyword:
``action_repeat``, ``max_steps`` (alias ``max_cycles``, PettingZoo's name: policy steps, not
20 ms cycles), ``normalized_actions``, ``perception_noise``, ``reward={...}``, ... Unknown
keys raise ConfigError (a ValueError), and so do spawn settings that do not fit the area.
``reset(options=...)`` takes ``curriculum``, ``opponent`` and ``league_opponent``, checked
before anything changes (a failed reset leaves the environment as it was); other options are
ignored with a warning, or raise with ``strict_options=True``. ``set_opponent(spec,
opponent_id, league=...)`` sets the opponent (or the curriculum's league member) for the next
reset on, checked at once.

## Version history
* v0: first release.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from soccer_marl.config import ConfigError, load
from soccer_marl.curriculum import Curriculum
from soccer_marl.envs.actions import UnknownAgentError
from soccer_marl.envs.infos import CURRICULUM_KEYS, InfoBook, outcome_code
from soccer_marl.envs.opponents import NO_ID, OpponentSlot
from soccer_marl.envs.players import TeamDrivers, action_bases, driven_players
from soccer_marl.envs.rendering import (
    RENDER_MODES,
    HumanViewer,
    OffscreenRenderer,
    available_render_modes,
)
from soccer_marl.tasks import TASKS
from soccer_marl.tasks.falls import cause_code
from soccer_marl.tasks.spawns import check_spawns
from soccer_marl.walking.params import WalkParams, load_walk_params
from soccer_marl.walking.walker import Walker, WalkerTeam
from soccer_marl.world.perception import PerceptionConfig
from soccer_marl.world.world import World

RESET_OPTIONS = ("curriculum", "opponent", "league_opponent")


def _checked_seed(seed: Any) -> int | None:
    """A reset seed: None or a non-negative integer (numpy integers too), as a Python int."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be None or a non-negative integer, got {seed!r}")
    return int(seed)


class SoccerEnv(ParallelEnv):
    """The racing or dribble task as a PettingZoo parallel environment (see the module doc)."""

    metadata = {"name": "soccer_marl_v0", "render_modes": list(RENDER_MODES), "render_fps": 10,
                "is_parallelizable": True}

    def __init__(self, task: str = "dribble", opponent: Any = None, curriculum: Any = None,
                 render_mode: str | None = None, config_path: str | None = None,
                 league_opponent: Any = None, players: Mapping[str, Any] | None = None,
                 **config: Any) -> None:
        if task not in TASKS:
            raise ValueError(f"unknown task {task!r}; choose one of {sorted(TASKS)}")
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"unknown render_mode {render_mode!r}; choose None or one of "
                             f"{list(RENDER_MODES)}")
        task_class, config_class = TASKS[task]
        #: what a copy is built with (:meth:`__reduce__`)
        self._arguments: dict[str, Any] = {
            "task": task, "opponent": opponent, "curriculum": curriculum,
            "render_mode": render_mode, "config_path": config_path,
            "league_opponent": league_opponent, "players": players, **config}
        if "max_cycles" in config:  # PettingZoo's name (pettingzoo.make's argument)
            if "max_steps" in config:
                raise ValueError("give max_steps or max_cycles (its PettingZoo alias), not both")
            config["max_steps"] = config.pop("max_cycles")
        self.config = load(config_class, config_path or f"env/{task}.yaml", **config)
        self.task = task_class(self.config)
        self.task_name = task
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_modes": available_render_modes(),
                         "render_fps": 1.0 / self.config.step_seconds}
        self.drivers: TeamDrivers | None = None  # players of a match of teams driven here
        if self.task.team_size > 1:
            if curriculum is not None or league_opponent is not None or opponent == "curriculum":
                raise ValueError(f"team_size={self.task.team_size}: a match of teams has no "
                                 f"curriculum or league opponent; drive players with policies "
                                 f"(opponent=SPEC for red, players={{name: SPEC}})")
            roster = self.task.roster  # type: ignore[attr-defined]
            self.drivers = TeamDrivers(roster, driven_players(roster, opponent, players),
                                       self.task.layout, task)
            opponent = None
        elif players is not None:
            raise ValueError("players= names the driven players of a match of teams: give "
                             "team_size=2 or 3 (1v1: opponent=SPEC)")
        self.opponent = OpponentSlot(task, opponent, contested=task_class.contested)
        self._next: dict[str, Any] = {}  # set_opponent's choices for the next reset
        if league_opponent is not None:
            self.set_opponent(league_opponent, league=True)
        self._curriculum: Curriculum | None = None
        if curriculum is not None or self.opponent.mode == "curriculum":
            self.set_curriculum(curriculum if curriculum is not None else Curriculum())

        self.world = World(self.task.scene())
        walk = load_walk_params(self.config.walk) if self.config.walk else WalkParams()
        perception = PerceptionConfig(noise=self.config.perception_noise)
        robots = self.task.robot_names
        self.walkers = [Walker(self.world, i, walk, perception, np.random.default_rng(i))
                        for i in range(len(robots))]
        self.team = WalkerTeam(self.walkers)  # ticks all walkers together, once per cycle
        driven = {self.opponent.robot, *(self.drivers.robots if self.drivers else ())}
        agent_ids = tuple(i for i in range(len(robots)) if i not in driven)
        self.task.bind(self.world, self.walkers, agent_ids)
        self.possible_agents = [robots[i] for i in agent_ids]
        self.agents: list[str] = []
        self._index = {name: i for i, name in enumerate(robots) if i in agent_ids}
        cfg = self.config
        self._observation_spaces = {a: self.task.layout.space() for a in self.possible_agents}
        #: what an action commands: its space, units and clipping
        self.skill = self.task.skill()
        self._action_spaces = {a: self.skill.space(cfg.normalized_actions)
                               for a in self.possible_agents}
        #: each agent's base when its actions are corrections (``action_base``), else {}
        self.bases = action_bases(cfg.action_base, self.possible_agents, task,
                                  self.task.layout, self.skill)
        self._observed: dict[str, np.ndarray] = {}  # each agent's latest observation
        n_state = len(self.task.state())
        self.state_space = spaces.Box(-50.0, 50.0, (n_state,), dtype=np.float32)
        self.np_random: np.random.Generator | None = None
        self.np_random_seed: int | None = None
        self._requests = [(0.0, 0.0, 0.0)] * len(robots)
        self._kicks: list[float | None] = [None] * len(robots)  # this step's kick directions
        self._draw = -1  # the mixture's opponent this episode (its index), -1 outside it
        self._steps = 0
        self._books = {a: InfoBook(self.task.terms, self._task_info((1.0, 1.0)))
                       for a in self.possible_agents}
        self._respawns = 0
        self._renderer: OffscreenRenderer | HumanViewer | None = None
        #: Called after every 20 ms cycle when set (video recording, debugging).
        self.cycle_hook: Any = None

    # -- spaces and names -------------------------------------------------------------------
    def _check_agent(self, agent: str) -> None:
        if agent not in self._observation_spaces:
            raise UnknownAgentError(f"unknown agent {agent!r}; this environment's agents are "
                                    f"{self.possible_agents}")

    def observation_space(self, agent: str) -> spaces.Box:
        self._check_agent(agent)
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        self._check_agent(agent)
        return self._action_spaces[agent]

    def observation_names(self, agent: str) -> tuple[str, ...]:
        """Names of ``agent``'s observation components, in order."""
        self._check_agent(agent)
        return self.task.layout.names

    # -- curriculum and opponents -----------------------------------------------------------
    @property
    def curriculum(self) -> Curriculum | None:
        """This environment's own copy of the curriculum (None without one)."""
        return self._curriculum

    @property
    def opponent_label(self) -> str:
        """What plays red this episode: "external", a policy spec ("scripted", a file, ...),
        a policy's class name, a curriculum stage ("frozen", "scripted", "league"); "none" in
        racing."""
        return self.opponent.label

    def _as_curriculum(self, curriculum: Any) -> Curriculum:
        """A checked, independent copy of ``curriculum`` (a Curriculum or its dict)."""
        if not self.task.contested:
            raise ValueError(f"the {self.task_name} task has no curriculum")
        if self.task.team_size > 1:
            raise ValueError(f"the curriculum plays 1v1; this environment has teams of "
                             f"{self.task.team_size}")
        if isinstance(curriculum, Curriculum):
            copy = curriculum.copy()
        elif isinstance(curriculum, Mapping):
            copy = Curriculum.from_dict(dict(curriculum))
        else:
            raise ValueError(f"curriculum must be a Curriculum or its dict, got {curriculum!r}")
        try:
            check_spawns(self.config.spawn, copy.scale_pairs())
        except ValueError as exc:
            raise ConfigError(f"curriculum: {exc}") from exc
        if self.opponent.robot is not None:  # the mixture's opponents are built now
            self.opponent.check_mixture(copy.mixture_names)
        return copy

    def set_curriculum(self, curriculum: Curriculum | Mapping[str, Any]) -> None:
        """Use (a copy of) ``curriculum`` from the next reset on."""
        self._curriculum = self._as_curriculum(curriculum)

    def set_opponent(self, spec: Any, opponent_id: int = NO_ID, *, league: bool = False
                     ) -> None:
        """From the next reset on, ``spec`` plays red: ``"curriculum"``, a policy spec
        ``policies.make_policy`` takes (a registered name, a policy file,
        ``"package.module:factory"``) or a policy object; with ``league=True`` it is the member
        the curriculum's ``"league"`` stage plays instead. ``opponent_id`` (an integer >= 0, -1
        for none) is reported as the infos' ``opponent_id`` of the episodes it plays. Built and
        checked now: an unknown spec raises ValueError (a missing policy file
        FileNotFoundError) and changes nothing. Reset options given later win over it."""
        self._check_not_teams("set_opponent()")
        if league:
            if self.opponent.robot is None:
                raise ValueError(f"a league opponent needs an internal opponent; this "
                                 f"environment was made with opponent={self.opponent.label!r}")
            self._next["league"] = self.opponent.league_member(spec, opponent_id)
        else:
            self._next["opponent"] = self.opponent.choose(spec, opponent_id)

    def _check_not_teams(self, what: str) -> None:
        if self.drivers is not None:
            raise ValueError(f"{what}: a match of teams drives its players as built "
                             f"(opponent=SPEC for red, players={{name: SPEC}}); build another "
                             f"environment to change them")

    def _read_options(self, options: Mapping[str, Any] | None) -> dict[str, Any]:
        """The reset options checked and built (a curriculum copy, an opponent choice, the
        league member), nothing applied yet."""
        if options is None:
            return {}
        if not isinstance(options, Mapping):
            raise ValueError(f"reset options must be a mapping, got {options!r}")
        unknown = [k for k in options if k not in RESET_OPTIONS]
        if unknown:
            message = (f"unknown reset option(s) {unknown}; known options are "
                       f"{list(RESET_OPTIONS)} (strict_options=True makes this an error)")
            if self.config.strict_options:
                raise ValueError(message)
            warnings.warn(message, stacklevel=3)
        read: dict[str, Any] = {}
        if "opponent" in options or "league_opponent" in options:
            self._check_not_teams("reset(options={'opponent' / 'league_opponent': ...})")
        if "curriculum" in options:
            read["curriculum"] = self._as_curriculum(options["curriculum"])
        if "opponent" in options:
            read["opponent"] = self.opponent.choose(options["opponent"])
        if "league_opponent" in options:
            read["league"] = self.opponent.league_member(options["league_opponent"])
        return read

    # -- the episode ------------------------------------------------------------------------
    def _seed(self, seed: int | None) -> None:
        self.np_random, self.np_random_seed = seeding.np_random(seed)
        for walker in self.walkers:
            walker.perception.rng = np.random.default_rng(int(self.np_random.integers(2**63)))

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        # Everything is checked before anything changes: a failed reset leaves the
        # environment as it was.
        seed = _checked_seed(seed)
        read = {**self._next, **self._read_options(options)}
        c = read.get("curriculum", self._curriculum)
        plan = self.opponent.plan(c.opponent_stage if c is not None else None,
                                  read.get("opponent"), read.get("league"),
                                  c.mixture_names if c is not None else ())
        self._curriculum = c
        self._next = {}
        if seed is not None or self.np_random is None:
            self._seed(seed)
        assert self.np_random is not None
        self._draw = c.draw(self.np_random) if plan.pool and c is not None else -1
        self.opponent.begin(plan, self._draw if plan.pool else None)
        scales = ((c.spawn_scale, c.opponent_spawn_scale) if c is not None else
                  self.task.spawn_scales())
        self.world.reset()
        self.task.place(self.np_random, scales, match=c is not None and c.match)
        for walker in self.walkers:
            walker.set_request(0.0, 0.0, 0.0)
        self.team.run(self.config.settle_cycles)
        self.task.begin()
        self.agents = list(self.possible_agents)
        self._steps = 0
        self._respawns = 0
        extra = self._task_info(scales)
        for book in self._books.values():
            book.reset(extra)
        if self.opponent.robot is not None:
            self.opponent.observe(self.task.observe(self.opponent.robot))
        if self.drivers is not None:
            self.drivers.reset()
            self._observe_drivers()
        observations = {a: self.task.observe(self._index[a]) for a in self.agents}
        for base in self.bases.values():
            base.reset()
        self._observed = observations
        if self.render_mode == "human":
            self.render()
        return observations, {a: self._books[a].snapshot() for a in self.agents}

    def _observe_drivers(self) -> None:
        assert self.drivers is not None
        for robot in self.drivers.robots:
            self.drivers.observe(robot, self.task.observe(robot))

    def _task_info(self, scales: tuple[float, float]) -> dict[str, int | float]:
        """The task's own info keys at a reset (see ``soccer_marl.envs.infos``)."""
        if not self.task.contested:
            return {}
        return {"opponent_respawns": 0, "spawn_scale": float(scales[0]),
                "opponent_spawn_scale": float(scales[1]), **self._curriculum_info(),
                "opponent_id": self.opponent.opponent_id, "opponent_draw": self._draw,
                "fall_cause": 0, **self.task.counters()}

    def _curriculum_info(self) -> dict[str, int]:
        c = self._curriculum
        values = (-1, -1, -1) if c is None else (c.steps, c.spawn_level, c.opponent_level)
        return dict(zip(CURRICULUM_KEYS, values, strict=True))

    def step(self, actions: Mapping[str, Any]) -> tuple[
            dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool],
            dict[str, dict[str, Any]]]:
        if not self.agents:
            raise RuntimeError("step() called with no live agents: the episode is over, call "
                               "reset()")
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions must be a dict {{agent: action}}, got {actions!r}")
        for agent in actions:
            if agent not in self.agents:
                raise UnknownAgentError(f"action for unknown or finished agent {agent!r}; "
                                        f"live agents are {self.agents}")
        cfg, task, requests, kicks = self.config, self.task, self._requests, self._kicks
        corrections: dict[str, float] = {}
        for agent in self.agents:
            if agent not in actions:
                raise ValueError(f"no action for live agent {agent!r}")
            if self.bases:  # the correction added to the base's action, the sum clipped
                request, kick = self.bases[agent].command(
                    self._observed[agent], actions[agent], cfg.normalized_actions, agent)
                corrections[agent] = self.skill.squared_fractions(
                    actions[agent], cfg.normalized_actions, agent)
            else:
                request, kick = self.skill.command(actions[agent], cfg.normalized_actions,
                                                   agent)
            requests[self._index[agent]] = request
            kicks[self._index[agent]] = kick
        if self.opponent.robot is not None:
            robot = self.opponent.robot
            requests[robot], kicks[robot] = self.opponent.command(self.skill)
        if self.drivers is not None:
            for robot, (request, kick) in self.drivers.commands(self.skill).items():
                requests[robot], kicks[robot] = request, kick
        for robot, (walker, request) in enumerate(zip(self.walkers, requests, strict=True)):
            walker.set_request(*request)
            if kicks[robot] is not None:
                task.kick(robot, kicks[robot])
        self.team.run(cfg.action_repeat, self.cycle_hook)
        self._steps += 1
        task.update()
        judgements = {a: task.judge(self._index[a], requests[self._index[a]],
                                    corrections.get(a, 0.0)) for a in self.agents}
        ended = any(j.outcome is not None for j in judgements.values())
        truncated = not ended and self._steps >= cfg.max_steps
        if not ended:
            respawned = task.maintain(self.np_random)
            if respawned:
                self._respawns += len(respawned)
                self.opponent.respawned()
        if self.opponent.robot is not None and not ended:
            self.opponent.observe(task.observe(self.opponent.robot))
        if self.drivers is not None and not ended:
            self._observe_drivers()
        observations = {a: task.observe(self._index[a]) for a in self.agents}
        self._observed = observations
        if task.advances_curriculum and self._curriculum is not None:
            self._curriculum.advance(steps=1)
        changed: dict[str, int | float] = {}
        if task.contested:
            changed = {"opponent_respawns": self._respawns, **self._curriculum_info(),
                       **task.counters()}
        seconds = round(self._steps * cfg.step_seconds, 6)
        rewards, infos = {}, {}
        for agent, j in judgements.items():
            rewards[agent] = j.reward
            book = self._books[agent]
            book.record(j.reward, j.weighted, j.raw, self._steps, seconds)
            if ended or truncated:
                changed["outcome"] = outcome_code(j.outcome or "time_limit")
                if task.contested:
                    changed["fall_cause"] = cause_code(task.fall_cause(self._index[agent])
                                                       if j.outcome == "fell" else None)
            book.update(changed)
            infos[agent] = book.snapshot()
        terminations = dict.fromkeys(self.agents, ended)
        truncations = dict.fromkeys(self.agents, truncated)
        if ended or truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        """A copy (``pickle``, ``copy.deepcopy``; SuperSuit's vector environments and
        ``AsyncVectorEnv`` copy the environment they are given) is a new environment built
        with the same arguments and this one's curriculum as it is now: not the episode in
        progress (reset it). MuJoCo's arrays are bound into the walking engines, the
        perception and the pose trackers as views, which a field-by-field copy would cut
        loose from the simulation."""
        arguments = dict(self._arguments)
        if self._curriculum is not None:
            arguments["curriculum"] = self._curriculum.to_dict()
        return _rebuild, (arguments,)

    # -- state, rendering, closing ----------------------------------------------------------
    def state(self) -> np.ndarray:
        """Global state in the field frame (robots' x, y, z, yaw; the ball's x, y)."""
        return self.task.state()

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; pass "
                                  "render_mode='rgb_array' or 'human' to the constructor")
            return None
        if self._renderer is None:
            if self.render_mode == "human":
                self._renderer = HumanViewer(self.world.model, self.world.data,
                                             self.config.render, self.metadata["render_fps"])
            else:
                self._renderer = OffscreenRenderer(self.world.model, self.config.render)
        return self._renderer.render(self.world.data, self.task.focus())

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _rebuild(arguments: dict[str, Any]) -> SoccerEnv:
    """A new environment from the arguments a copied one was built with."""
    return SoccerEnv(**arguments)


def parallel_env(task: str = "dribble", opponent: Any = None, curriculum: Any = None,
                 render_mode: str | None = None, **config: Any) -> SoccerEnv:
    """The parallel environment of ``task`` (see this module's documentation)."""
    return SoccerEnv(task=task, opponent=opponent, curriculum=curriculum,
                     render_mode=render_mode, **config)


#: The unwrapped environment class (PettingZoo's naming).
raw_env = SoccerEnv


def env(**kwargs: Any) -> Any:
    """The AEC form of :func:`parallel_env` (``parallel_to_aec``)."""
    return parallel_to_aec(parallel_env(**kwargs))
