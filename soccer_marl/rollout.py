"""The one episode driver: policies play an environment's agents from a reset to the end.

Evaluations, tournaments, videos and the benches play episodes through :func:`play`: it resets
the policies and the environment (with a seed, or unseeded to go on with its stream), gives each
agent its policy's action in the units the environment takes (the skill's conversion,
:meth:`soccer_marl.skills.WalkSkill.action_for`), steps until every agent is done (or
``max_steps`` have been played), and calls the hooks: ``on_reset(observations, infos)`` once
after the reset, ``on_step(step)`` after every step with what it returned. :class:`Stepper`
steps on across episodes (the benches), :func:`step_on` one Gymnasium copy of a vector
environment (the training adapters' copies), :func:`step_all_on` a parallel one (their seat
pairs).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from policies.base import team_player


@dataclass(frozen=True)
class Step:
    """What one step of the environment returned (PettingZoo's parallel API)."""

    observations: dict[str, np.ndarray]
    rewards: dict[str, float]
    terminations: dict[str, bool]
    truncations: dict[str, bool]
    infos: dict[str, dict[str, Any]]


@dataclass
class Episode:
    """An episode as played: its steps, each agent's return and last infos, and whether it
    ended (rather than ``max_steps`` stopping the play)."""

    steps: int = 0
    returns: dict[str, float] = field(default_factory=dict)
    infos: dict[str, dict[str, Any]] = field(default_factory=dict)
    ended: bool = False


def _seated(env: Any, policies: Mapping[str, Any]) -> dict[str, Any]:
    """Each agent's policy, checked, as it plays its seat: in a match of teams a policy that
    reads the 1v1 observation plays from the 1v1 view (:func:`policies.base.team_player`)."""
    missing = [a for a in env.possible_agents if a not in policies]
    if missing:
        raise ValueError(f"no policy for agent(s) {missing}; agents are {env.possible_agents}")
    if env.task.team_size == 1:
        return dict(policies)
    return {a: team_player(p, env.task.layout) for a, p in policies.items()}


def _actions(env: Any, policies: Mapping[str, Any],
             observations: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Each live agent's action in the units ``env`` takes."""
    normalized = bool(env.config.normalized_actions)
    return {a: env.skill.action_for(policies[a], observations[a], normalized)
            for a in env.agents}


def play(env: Any, policies: Mapping[str, Any], seed: int | None = None, *,
         options: Mapping[str, Any] | None = None, max_steps: int | None = None,
         on_reset: Callable[[dict[str, np.ndarray], dict[str, dict[str, Any]]], Any] | None = None,
         on_step: Callable[[Step], Any] | None = None, reset_policies: bool = True) -> Episode:
    """Play one episode of ``env`` (a PettingZoo parallel environment of this project), each
    agent acting with ``policies[agent]``, from ``env.reset(seed=seed, options=options)``."""
    policies = _seated(env, policies)
    if reset_policies:
        for agent in env.possible_agents:
            policies[agent].reset()
    observations, infos = env.reset(seed=seed, options=options)
    if on_reset is not None:
        on_reset(observations, infos)
    episode = Episode(returns={a: 0.0 for a in env.agents}, infos=infos)
    while env.agents and (max_steps is None or episode.steps < max_steps):
        step = Step(*env.step(_actions(env, policies, observations)))
        observations = step.observations
        episode.steps += 1
        for agent, reward in step.rewards.items():
            episode.returns[agent] += float(reward)
        episode.infos = step.infos
        if on_step is not None:
            on_step(step)
    episode.ended = not env.agents
    return episode


class Stepper:
    """Steps an environment on and on, each agent acting with its policy: reset with ``seed``
    now, then, whenever an episode ends, reset unseeded (the policies too) and go on; for the
    benches, which time steps rather than episodes."""

    def __init__(self, env: Any, policies: Mapping[str, Any], seed: int | None = None) -> None:
        self.env, self.policies = env, _seated(env, policies)
        self.resets = 0  # resets after the first
        for policy in self.policies.values():
            policy.reset()
        self.observations, _ = env.reset(seed=seed)

    def step(self) -> Step:
        """One step (after a reset, if the last step ended the episode)."""
        env = self.env
        if not env.agents:
            for policy in self.policies.values():
                policy.reset()
            self.observations, _ = env.reset()
            self.resets += 1
        step = Step(*env.step(_actions(env, self.policies, self.observations)))
        self.observations = step.observations
        return step

    def run(self, steps: int) -> None:
        """``steps`` steps."""
        for _ in range(steps):
            self.step()


def step_all_on(env: Any, actions: Mapping[str, Any]) -> tuple[
        dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool],
        dict[str, dict[str, Any]], bool]:
    """One step of a PettingZoo parallel environment that goes on across episodes, as a
    training copy's seat pair does: ``env.step(actions)``, and when the episode ended (no
    agent left), a reset (unseeded) whose first observations are returned in place of the
    last; then whether it ended."""
    observations, rewards, terminations, truncations, infos = env.step(actions)
    ended = not env.agents
    if ended:
        observations, _ = env.reset()
    return observations, rewards, terminations, truncations, infos, ended


def step_on(env: Any, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
    """One step of a Gymnasium environment (``SingleAgentEnv``) that goes on across episodes,
    as a vector environment's copy does: ``env.step(action)``, and when the episode ended, a
    reset (unseeded: its stream goes on) whose first observation is returned in place of the
    last, with the ended episode's reward, flags and final info."""
    observation, reward, terminated, truncated, info = env.step(action)
    if terminated or truncated:
        observation, _ = env.reset()
    return observation, reward, terminated, truncated, info
