"""A Gymnasium view of the learner, the opponent (if any) driven inside the environment.

For single-agent learners (Stable-Baselines3 and the like)::

    env = SingleAgentEnv(task="dribble", opponent="scripted", normalized_actions=True)
    # or gymnasium.make("SoccerMarl/Dribble-v0", opponent="scripted") after import soccer_marl

Spaces, rewards, infos and the episode's end are the parallel environment's, for its one agent.
SB3 learns best with ``normalized_actions=True``.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from soccer_marl.envs.opponents import NO_ID
from soccer_marl.envs.parallel_env import SoccerEnv

#: The internal opponent of each contested task when none is given.
DEFAULT_OPPONENTS = {"dribble": "scripted", "game": "scripted-player"}

class SingleAgentEnv(gymnasium.Env):
    """The learner of :class:`SoccerEnv` as a ``gymnasium.Env``."""

    metadata = {"render_modes": list(SoccerEnv.metadata["render_modes"]),
                "render_fps": SoccerEnv.metadata["render_fps"]}

    def __init__(self, task: str = "dribble", opponent: Any = None,
                 curriculum: Any = None, render_mode: str | None = None, **config: Any) -> None:
        """``opponent``: dribble only; None means "scripted"."""
        if opponent is None and task in DEFAULT_OPPONENTS:
            opponent = DEFAULT_OPPONENTS[task]
        if opponent == "external":
            raise ValueError("the single-agent view needs an internal opponent ('frozen', "
                             "'scripted', 'curriculum' or a policy), not 'external'")
        self.env = SoccerEnv(task=task, opponent=opponent, curriculum=curriculum,
                             render_mode=render_mode, **config)
        if len(self.env.possible_agents) != 1:
            self.env.close()
            raise ValueError(f"the single-agent view needs exactly one agent; this environment "
                             f"has {self.env.possible_agents}: drive the others with "
                             f"players={{name: policy spec}}")
        (self.agent,) = self.env.possible_agents
        self.observation_space = self.env.observation_space(self.agent)
        self.action_space = self.env.action_space(self.agent)
        self.metadata = self.env.metadata
        self.render_mode = render_mode

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        observations, infos = self.env.reset(seed=seed, options=options)
        self._np_random = self.env.np_random
        self._np_random_seed = self.env.np_random_seed
        return observations[self.agent], infos[self.agent]

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = self.agent
        observations, rewards, terminations, truncations, infos = self.env.step({a: action})
        return (observations[a], float(rewards[a]), bool(terminations[a]),
                bool(truncations[a]), infos[a])

    def set_curriculum(self, curriculum: Any) -> None:
        """Use (a copy of) ``curriculum`` from the next reset on (``VecEnv.env_method``)."""
        self.env.set_curriculum(curriculum)

    def set_opponent(self, spec: Any, opponent_id: int = NO_ID, *, league: bool = False
                     ) -> None:
        """From the next reset on, ``spec`` plays the opponent (with ``league=True``: the
        curriculum's league stage), its episodes reporting ``opponent_id`` in their infos
        (:meth:`SoccerEnv.set_opponent`); an unknown spec raises ValueError at once."""
        self.env.set_opponent(spec, opponent_id, league=league)

    def observation_names(self) -> tuple[str, ...]:
        """Names of the observation components, in order."""
        return self.env.observation_names(self.agent)

    def render(self) -> np.ndarray | None:
        return self.env.render()

    def close(self) -> None:
        self.env.close()
