"""rsl-rl's vectorised-environment interface over copies of the learner's single-agent view.

``rsl_rl.env.VecEnv`` (rsl-rl-lib 5.x) wants batched torch tensors, observations as a
``TensorDict`` of groups, auto-resetting copies, and ``extras["time_outs"]`` so that PPO can
bootstrap through truncations::

    from rsl_rl.runners import OnPolicyRunner
    from soccer_marl.adapters.rsl_rl import RslRlVecEnv

    env = RslRlVecEnv("racing", num_envs=8, workers=2, seed=0)
    runner = OnPolicyRunner(env, train_cfg, log_dir="runs/racing", device="cpu")
    runner.learn(num_learning_iterations=500)

The observation group is ``"policy"`` (``obs_groups = {"actor": ["policy"], "critic":
["policy"]}``). With ``workers`` > 0 the copies are split over that many processes ("spawn"),
one or more copies each; ``workers=0`` steps them all in this process. Copy ``i`` is seeded with
``seed + i`` at its first reset and continues its own random streams after that, so the same
seed gives the same episodes whatever the number of workers. Opponents given as policy objects
must be picklable when ``workers`` > 0.

When a copy's episode ends, the observation returned for it is the first of its next episode
(rsl-rl's convention); ``extras["log"]`` reports the finished episodes' mean return, length and
outcome rates.
"""

from __future__ import annotations

import contextlib
import multiprocessing
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from soccer_marl.envs.infos import outcome_name
from soccer_marl.envs.single_agent import SingleAgentEnv

#: The observation group the environment provides.
OBSERVATION_GROUP = "policy"


class _Copies:
    """Some copies of the learner's environment, stepped in this process."""

    def __init__(self, task: str, seeds: Sequence[int], kwargs: Mapping[str, Any]) -> None:
        self.envs = [SingleAgentEnv(task=task, **kwargs) for _ in seeds]
        self.seeds = list(seeds)

    def reset(self) -> np.ndarray:
        return np.stack([env.reset(seed=s)[0] for env, s in zip(self.envs, self.seeds,
                                                                 strict=True)])

    def step(self, actions: np.ndarray) -> tuple[Any, ...]:
        obs, rewards, terms, truncs, ended = [], [], [], [], []
        for env, action in zip(self.envs, actions, strict=True):
            o, r, term, trunc, info = env.step(action)
            if term or trunc:
                ended.append({"return": info["episode_return"], "length": info["episode_steps"],
                              "outcome": outcome_name(info)})
                o, _ = env.reset()
            else:
                ended.append(None)
            obs.append(o)
            rewards.append(r)
            terms.append(term)
            truncs.append(trunc)
        return (np.stack(obs), np.asarray(rewards, dtype=np.float32), np.asarray(terms),
                np.asarray(truncs), ended)

    def set_curriculum(self, curriculum: Any) -> None:
        for env in self.envs:
            env.set_curriculum(curriculum)

    def close(self) -> None:
        for env in self.envs:
            env.close()


def _worker(conn: Any, task: str, seeds: Sequence[int], kwargs: Mapping[str, Any]) -> None:
    """A worker process: serve (command, argument) requests on ``conn`` until "close"."""
    try:
        copies = _Copies(task, seeds, kwargs)
        conn.send(("ok", None))
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises it
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    while True:
        command, argument = conn.recv()
        if command == "close":
            copies.close()
            conn.close()
            return
        try:
            conn.send(("ok", getattr(copies, command)(*argument)))
        except Exception as exc:  # noqa: BLE001
            conn.send(("error", f"{type(exc).__name__}: {exc}"))


class RslRlVecEnv(VecEnv):
    """``num_envs`` auto-resetting copies of ``task``'s learner as an rsl-rl ``VecEnv``.

    ``opponent``, ``curriculum`` and any other keyword go to each copy's
    :class:`~soccer_marl.envs.single_agent.SingleAgentEnv` (dribble's default opponent is the
    scripted dribbler). ``device`` is where the tensors live.
    """

    def __init__(self, task: str = "racing", num_envs: int = 4, workers: int = 0, seed: int = 0,
                 device: str | torch.device = "cpu", **env_kwargs: Any) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs}")
        if workers < 0:
            raise ValueError(f"workers must be non-negative, got {workers}")
        seeds = [seed + i for i in range(num_envs)]
        self._local = _Copies(task, seeds, env_kwargs) if workers == 0 else None
        # The spaces from one copy: this process's first, or a probe (which also checks the
        # task and the config before any worker starts).
        probe = self._local.envs[0] if self._local else SingleAgentEnv(task=task, **env_kwargs)
        self.observation_space = probe.observation_space
        self.action_space = probe.action_space
        self.observation_names = probe.observation_names()
        self.max_episode_length = probe.env.config.max_steps
        self.task = task
        self.num_envs = num_envs
        self.num_actions = int(self.action_space.shape[0])
        self.device = device
        self.cfg = {"task": task, "num_envs": num_envs, "workers": workers, "seed": seed,
                    **env_kwargs}
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long, device=device)
        self._pipes: list[Any] = []
        self._processes: list[Any] = []
        if self._local is not None:
            self._sizes = [num_envs]  # copies per part: one part here, or one per worker
        else:
            probe.close()
            groups = np.array_split(seeds, min(workers, num_envs))
            self._sizes = [len(g) for g in groups]
            self._start_workers(task, groups, env_kwargs)
        self._obs = self._to_tensor(np.concatenate(self._call("reset")))

    # -- rsl-rl's interface -----------------------------------------------------------------
    def get_observations(self) -> TensorDict:
        return TensorDict({OBSERVATION_GROUP: self._obs}, batch_size=[self.num_envs],
                          device=self.device)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor,
                                                    dict[str, Any]]:
        a = actions.detach().to("cpu").numpy() if isinstance(actions, torch.Tensor) else \
            np.asarray(actions)
        if a.shape != (self.num_envs, self.num_actions):
            raise ValueError(f"actions must have shape ({self.num_envs}, {self.num_actions}), "
                             f"got {tuple(a.shape)}")
        if not np.isfinite(a).all():
            raise ValueError("actions must be finite (NaN or infinity from the policy?)")
        parts = self._call("step", np.array_split(a, np.cumsum(self._sizes)[:-1]))
        obs = np.concatenate([p[0] for p in parts])
        rewards = np.concatenate([p[1] for p in parts])
        terms = np.concatenate([p[2] for p in parts])
        truncs = np.concatenate([p[3] for p in parts])
        ended = [e for p in parts for e in p[4]]
        dones = terms | truncs
        self.episode_length_buf += 1
        self.episode_length_buf[torch.from_numpy(dones).to(self.device)] = 0
        self._obs = self._to_tensor(obs)
        extras: dict[str, Any] = {
            "time_outs": self._to_tensor(truncs & ~terms),
            "log": _episode_log([e for e in ended if e is not None]),
        }
        return (self.get_observations(), self._to_tensor(rewards), self._to_tensor(dones),
                extras)

    # -- curriculum and closing ---------------------------------------------------------------
    def set_curriculum(self, curriculum: Any) -> None:
        """Every copy uses (a copy of) ``curriculum`` from its next reset on."""
        self._call("set_curriculum", [curriculum] * len(self._sizes))

    def close(self) -> None:
        """Close the copies and stop the workers."""
        if self._local is not None:
            self._local.close()
            self._local = None
        for pipe in self._pipes:
            with contextlib.suppress(BrokenPipeError, OSError):
                pipe.send(("close", ()))
        for process in self._processes:
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
        self._pipes, self._processes = [], []

    def __del__(self) -> None:
        # Only builtins here: at interpreter exit the module's globals (contextlib, ...) may
        # already be None. Nothing to do once closed, or when __init__ failed before the
        # attributes existed.
        if getattr(self, "_local", None) is None and not getattr(self, "_pipes", None):
            return
        try:  # noqa: SIM105 - contextlib may be gone at interpreter exit
            self.close()
        except Exception:  # noqa: BLE001, S110 - a finaliser must not raise
            pass

    # -- plumbing -----------------------------------------------------------------------------
    def _start_workers(self, task: str, seed_groups: Sequence[np.ndarray],
                       kwargs: Mapping[str, Any]) -> None:
        context = multiprocessing.get_context("spawn")
        for seeds in seed_groups:
            parent, child = context.Pipe()
            process = context.Process(target=_worker, daemon=True,
                                      args=(child, task, [int(s) for s in seeds], dict(kwargs)))
            process.start()
            child.close()
            self._pipes.append(parent)
            self._processes.append(process)
        for pipe in self._pipes:
            self._receive(pipe)

    def _call(self, command: str, arguments: Sequence[Any] | None = None) -> list[Any]:
        """Run ``command`` on every part (this process's copies, or each worker's), part ``k``
        with ``arguments[k]`` if given; the parts' results in order."""
        per_part = [()] * len(self._sizes) if arguments is None else [(a,) for a in arguments]
        if self._local is not None:
            return [getattr(self._local, command)(*per_part[0])]
        if not self._pipes:
            raise RuntimeError("the environment is closed")
        for pipe, args in zip(self._pipes, per_part, strict=True):
            pipe.send((command, args))
        return [self._receive(pipe) for pipe in self._pipes]

    @staticmethod
    def _receive(pipe: Any) -> Any:
        try:
            status, value = pipe.recv()
        except EOFError as exc:
            raise RuntimeError("an environment worker process died") from exc
        if status == "error":
            raise RuntimeError(f"an environment worker failed: {value}")
        return value

    def _to_tensor(self, array: np.ndarray) -> torch.Tensor:
        return torch.from_numpy(np.ascontiguousarray(array, dtype=np.float32)).to(self.device)


def _episode_log(ended: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Mean return and length and the outcome rates of the episodes that just ended."""
    if not ended:
        return {}
    log = {"/episode/return": float(np.mean([e["return"] for e in ended])),
           "/episode/length": float(np.mean([e["length"] for e in ended]))}
    for outcome in sorted({e["outcome"] for e in ended}):
        log[f"/outcome/{outcome}"] = sum(e["outcome"] == outcome for e in ended) / len(ended)
    return log
