"""Copies of the learner's environment stepped in one process, over buffers that one vector
step reads and writes (shared memory between processes, or this process's), and their actions
sampled from an actor during a rollout."""

from __future__ import annotations

import functools
import pickle
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict

from soccer_marl.adapters.numpy_actor import GaussianActor
from soccer_marl.envs.opponents import SEAT_PAIR_ID
from soccer_marl.envs.parallel_env import SoccerEnv
from soccer_marl.envs.single_agent import SingleAgentEnv
from soccer_marl.rollout import step_all_on, step_on

#: The observation group the environment provides.
OBSERVATION_GROUP = "policy"


class Buffers:
    """The arrays one vector step reads and writes, over one flat buffer (shared memory or
    this process's), for rows ``start:stop`` of ``num_envs`` copies."""

    #: (name, dtype, columns: "actions" | "obs" | "info" | None for one value per copy)
    LAYOUT = (("actions", np.float32, "actions"), ("obs", np.float32, "obs"),
              ("rewards", np.float32, None), ("terms", np.bool_, None),
              ("truncs", np.bool_, None), ("infos", np.float64, "info"))

    def __init__(self, buffer: Any, num_envs: int, sizes: Mapping[str, int],
                 rows: slice | None = None) -> None:
        rows = rows or slice(0, num_envs)
        offset = 0
        for name, dtype, columns in self.LAYOUT:
            shape = (num_envs,) if columns is None else (num_envs, sizes[columns])
            array = np.ndarray(shape, dtype=dtype, buffer=buffer, offset=offset)
            setattr(self, name, array[rows])
            offset += _aligned(array.nbytes)

    @classmethod
    def nbytes(cls, num_envs: int, sizes: Mapping[str, int]) -> int:
        """Bytes of the flat buffer for ``num_envs`` copies."""
        return sum(_aligned(np.dtype(dtype).itemsize * num_envs
                            * (1 if columns is None else sizes[columns]))
                   for _, dtype, columns in cls.LAYOUT)


def _aligned(n: int) -> int:
    return (n + 7) // 8 * 8


#: What a seat pair's two-agent environment is built without: the learner's opponent is
#: itself.
_NOT_FOR_PAIRS = ("opponent", "curriculum", "league_opponent")
#: Added to a pair's first row's seed for its two-agent environment's first reset.
PAIR_SEED_OFFSET = 1_000_003


class Copies:
    """Some copies of the learner's environment, stepped in this process, reading their
    actions from and writing their results to ``buffers``.

    ``pairs``: rows ``k`` whose rows ``k`` and ``k + 1`` are a *seat pair*: while
    :meth:`play_both_seats` is on, the two rows are the two agents (blue, red) of one
    two-agent environment in which the learner plays itself, both seats' experience
    collected; otherwise each row is a learner's view like any other."""

    def __init__(self, task: str, seeds: Sequence[int], kwargs: Mapping[str, Any],
                 info_keys: Sequence[str], buffers: Buffers,
                 first: SingleAgentEnv | None = None, pairs: Sequence[int] = ()) -> None:
        """``first``: an environment already built to use as the first copy."""
        self.envs = [first or SingleAgentEnv(task=task, **kwargs),
                     *(SingleAgentEnv(task=task, **kwargs) for _ in seeds[1:])]
        self.seeds = list(seeds)
        self.info_keys = tuple(info_keys)
        self.buffers = buffers
        self._rng: np.random.Generator | None = None  # a GaussianActor's sampling stream
        self.task = task
        self.kwargs = {k: v for k, v in kwargs.items() if k not in _NOT_FOR_PAIRS}
        self.pairs = tuple(int(k) for k in pairs)
        if any(k + 1 >= len(self.envs) or k < 0 for k in self.pairs) or len(
                {r for k in self.pairs for r in (k, k + 1)}) != 2 * len(self.pairs):
            raise ValueError(f"seat pairs {list(self.pairs)} must be distinct rows k, k + 1 of "
                             f"these {len(self.envs)} copies")
        self.both_seats = False
        self._pair_envs: dict[int, SoccerEnv] = {}
        self._paired: frozenset[int] = frozenset()  # rows a two-agent environment steps now

    def reset(self, seeds: Sequence[int] | None = None) -> None:
        """Reset every copy (seeded ``seeds``, else their first seeds) into ``buffers.obs``."""
        seeds = list(seeds or self.seeds)
        for k, (env, s) in enumerate(zip(self.envs, seeds, strict=True)):
            if k not in self._paired:
                self.buffers.obs[k] = env.reset(seed=int(s))[0]
        for k, env in self._pair_envs.items() if self._paired else ():
            obs, _ = env.reset(seed=int(seeds[k]) + PAIR_SEED_OFFSET)
            self.buffers.obs[k], self.buffers.obs[k + 1] = obs["blue"], obs["red"]

    def step(self) -> None:
        b = self.buffers
        paired = self._paired
        for k, env in enumerate(self.envs):
            if k in paired:
                continue
            o, r, term, trunc, info = step_on(env, b.actions[k])
            if term or trunc:
                b.infos[k] = [info[key] for key in self.info_keys]
            b.obs[k] = o
            b.rewards[k] = r
            b.terms[k] = term
            b.truncs[k] = trunc
        for k, env in self._pair_envs.items() if paired else ():
            self._step_pair(k, env)

    def _step_pair(self, k: int, env: SoccerEnv) -> None:
        """One step of the seat pair at rows k (blue) and k + 1 (red), reset when it ended."""
        b = self.buffers
        obs, rewards, terms, truncs, infos, ended = step_all_on(
            env, {"blue": b.actions[k], "red": b.actions[k + 1]})
        for row, agent in ((k, "blue"), (k + 1, "red")):
            if ended:
                b.infos[row] = [SEAT_PAIR_ID if key == "opponent_id" else infos[agent][key]
                                for key in self.info_keys]
            b.obs[row] = obs[agent]
            b.rewards[row] = rewards[agent]
            b.terms[row] = terms[agent]
            b.truncs[row] = truncs[agent]

    def play_both_seats(self, on: bool) -> None:
        """From now on the seat pairs' rows play both seats of one environment (``on``) or
        each its own learner's view; either way those rows start new episodes now (between
        rollouts, as a reset does); a no-op when nothing changes."""
        if bool(on) == self.both_seats or not self.pairs:
            return
        b = self.buffers
        self.both_seats = bool(on)
        for k in self.pairs:
            if on:
                env = self._pair_envs.get(k)
                if env is None:
                    env = self._pair_envs[k] = SoccerEnv(task=self.task, opponent="external",
                                                         **self.kwargs)
                obs, infos = env.reset(seed=int(self.seeds[k]) + PAIR_SEED_OFFSET)
                self._check_pair_infos(env, infos)
                b.obs[k], b.obs[k + 1] = obs["blue"], obs["red"]
            else:
                for row in (k, k + 1):
                    b.obs[row] = self.envs[row].reset()[0]
        self._paired = frozenset(r for k in self.pairs for r in (k, k + 1)) if on else \
            frozenset()

    def _check_pair_infos(self, env: SoccerEnv, infos: dict[str, dict[str, Any]]) -> None:
        """ValueError unless the pair's environment has the two 1v1 agents and the infos of
        the learner's view (its first reset's ``infos``)."""
        missing = [key for key in self.info_keys if key not in infos.get("blue", {})]
        if env.possible_agents != ["blue", "red"] or missing:
            raise ValueError(f"seat pairs need the 1v1 dribble's two agents and infos; got "
                             f"agents {env.possible_agents}, missing infos {missing}")

    def rollout(self, actor: Any, num_steps: int, seed: int | None = None) -> dict[str, Any]:
        """``num_steps`` steps of every copy with actions sampled from ``actor`` (an rsl-rl
        model with an output distribution, a :class:`GaussianActor`, or the pickle of either);
        ``seed`` seeds the sampling first (None: the stream goes on: torch's for a model, this
        part's NumPy generator for a :class:`GaussianActor`). What
        :meth:`RslRlVecEnv.rollout` assembles."""
        if isinstance(actor, bytes):
            actor = pickle.loads(actor)  # noqa: S301 - the trainer's own actor, from its pipe
        if isinstance(actor, GaussianActor):
            if seed is not None or self._rng is None:
                self._rng = _generator(self.seeds[0] if seed is None else seed)
            sample = functools.partial(actor.sample, rng=self._rng)
        else:
            if seed is not None:
                torch.manual_seed(seed)
            sample = functools.partial(_sample_torch, actor)
        b = self.buffers
        n = len(self.envs)
        obs = np.empty((num_steps + 1, *b.obs.shape), dtype=np.float32)
        actions = np.empty((num_steps, *b.actions.shape), dtype=np.float32)
        log_probs = np.empty((num_steps, n), dtype=np.float32)
        rewards = np.empty((num_steps, n), dtype=np.float32)
        terms = np.empty((num_steps, n), dtype=np.bool_)
        truncs = np.empty((num_steps, n), dtype=np.bool_)
        params: list[np.ndarray] = []
        ended: list[tuple[int, int, np.ndarray]] = []
        obs[0] = b.obs
        with torch.inference_mode():
            for t in range(num_steps):
                actions[t], log_probs[t], step_params = sample(obs[t])
                for i, p in enumerate(step_params):
                    if t == 0:
                        params.append(np.empty((num_steps, *p.shape), dtype=np.float32))
                    params[i][t] = p
                if not np.isfinite(actions[t]).all():
                    raise ValueError("the actor's actions are not finite (NaN or infinity in "
                                     "its weights?)")
                b.actions[:] = actions[t]
                self.step()
                obs[t + 1] = b.obs
                rewards[t], terms[t], truncs[t] = b.rewards, b.terms, b.truncs
                ended.extend((t, int(k), b.infos[k].copy())
                             for k in np.flatnonzero(b.terms | b.truncs))
        return {"obs": obs, "actions": actions, "log_probs": log_probs, "params": params,
                "rewards": rewards, "terms": terms, "truncs": truncs, "ended": ended}

    def cpu_seconds(self) -> float:
        return time.process_time()

    def set_curriculum(self, curriculum: Any) -> None:
        for env in self.envs:
            env.set_curriculum(curriculum)

    def set_opponents(self, assignments: Sequence[tuple[int, Any, int, bool]]) -> None:
        """``(copy, spec, opponent_id, league)``: each copy's opponent from its next reset on
        (``copy`` indexes this part's copies)."""
        for k, spec, opponent_id, league in assignments:
            try:
                self.envs[k].set_opponent(spec, opponent_id, league=league)
            except FileNotFoundError as exc:  # a missing policy file: a bad spec like any other
                raise ValueError(str(exc)) from None

    def close(self) -> None:
        for env in (*self.envs, *self._pair_envs.values()):
            env.close()


def _generator(seed: int) -> np.random.Generator:
    """A NumPy generator for any integer ``seed``, negative ones too (as ``torch.manual_seed``
    takes them): seeded with the non-negative integer 2|seed| (+1 when negative)."""
    seed = int(seed)
    return np.random.default_rng(2 * abs(seed) + (seed < 0))


def _sample_torch(actor: Any, obs: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """(actions, log-probabilities, distribution params) of an rsl-rl model sampling for the
    observations ``obs`` ``[N, d]``, as ``PPO.act`` samples them."""
    group = TensorDict({OBSERVATION_GROUP: torch.from_numpy(obs)}, batch_size=[len(obs)])
    a = actor(group, stochastic_output=True)
    return (a.numpy(), actor.get_output_log_prob(a).numpy(),
            [p.numpy() for p in actor.output_distribution_params])
