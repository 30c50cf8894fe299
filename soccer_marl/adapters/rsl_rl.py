"""rsl-rl's vectorised-environment interface over copies of the learner's single-agent view.

``rsl_rl.env.VecEnv`` (rsl-rl-lib 5.x and 6.x) wants batched torch tensors, observations as a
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

A vector step costs one byte each way per worker: actions, observations, rewards, episode ends
and the final infos of finished episodes live in one shared-memory block
(``multiprocessing.shared_memory``) that every worker reads and writes its own rows of; only
the rare commands (reset, a new curriculum, new opponents, close) are pickled.

Opponents change while training runs: :meth:`RslRlVecEnv.set_opponent` (one spec, for every
copy or some) and :meth:`RslRlVecEnv.set_opponents` (a spec per copy) send policy specs (names or
policy files, as ``policies.make_policy`` takes them) to the copies, which build them (a file is
loaded in the worker that needs it and kept under its path and sha256) and play them from their
next episode on; ``league=True`` sets the member the curriculum's ``"league"`` stage plays. A
spec a copy cannot build is a ValueError in the caller.

When a copy's episode ends, the observation returned for it is the first of its next episode
(rsl-rl's convention); ``extras["log"]`` reports the finished episodes' mean return, length,
reward terms and outcome rates, and :meth:`RslRlVecEnv.drain_episodes` hands their final infos
(flat, numeric: :mod:`soccer_marl.envs.infos`, with ``copy``: the copy that played it, and,
in the dribble, ``opponent_id``: the id its opponent was set with) to a trainer.

The copies and their buffers are :mod:`soccer_marl.adapters.copies`; the worker processes'
protocol :mod:`soccer_marl.adapters.worker_protocol`; the NumPy copy of a Gaussian actor
:mod:`soccer_marl.adapters.numpy_actor`.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import pickle
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from multiprocessing import shared_memory
from typing import Any

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from soccer_marl.adapters.copies import OBSERVATION_GROUP, Buffers, Copies
from soccer_marl.adapters.numpy_actor import GaussianActor
from soccer_marl.adapters.worker_protocol import DONE, STEP, worker
from soccer_marl.envs.infos import PREFIXES, episode_log
from soccer_marl.envs.opponents import NO_ID
from soccer_marl.envs.single_agent import SingleAgentEnv


def _groups(num_envs: int, workers: int, pairs: Sequence[int]) -> list[np.ndarray]:
    """The copies' rows split over ``workers`` as evenly as can be without splitting a seat
    pair (rows k, k + 1 for k in ``pairs``) between two workers."""
    sizes = [len(g) for g in np.array_split(np.arange(num_envs), workers)]
    bounds = [b + 1 if b - 1 in pairs else b for b in np.cumsum([0, *sizes]).tolist()]
    return [np.arange(lo, hi) for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)
            if hi > lo]


#: Finished episodes kept for :meth:`RslRlVecEnv.drain_episodes` (the oldest are dropped).
EPISODE_BUFFER = 10_000


@dataclass
class Rollout:
    """``num_steps`` vector steps collected by :meth:`RslRlVecEnv.rollout` (T steps, N copies).

    ``observations[t]`` is what the actions ``actions[t]`` were sampled on (T + 1 rows: the
    last is the observation after the rollout); a copy whose episode ended at step t
    (``dones[t]``; ``time_outs[t]``: by truncation, not termination) has the first observation
    of its next episode in row t + 1. ``logs[t]`` is step t's ``extras["log"]``.
    """

    observations: torch.Tensor  # (T + 1, N, observations)
    actions: torch.Tensor  # (T, N, actions)
    log_probs: torch.Tensor  # (T, N)
    distribution_params: tuple[torch.Tensor, ...]  # each (T, N, ...): Gaussian: mean, std
    rewards: torch.Tensor  # (T, N)
    dones: torch.Tensor  # (T, N), 1.0 where an episode ended
    time_outs: torch.Tensor  # (T, N), 1.0 where it was truncated
    logs: list[dict[str, float]]

    def group(self, t: int) -> TensorDict:
        """Observations row ``t`` as rsl-rl's observation ``TensorDict``."""
        return TensorDict({OBSERVATION_GROUP: self.observations[t]},
                          batch_size=[self.observations.shape[1]])


class RslRlVecEnv(VecEnv):
    """``num_envs`` auto-resetting copies of ``task``'s learner as an rsl-rl ``VecEnv``.

    ``opponent``, ``curriculum`` and any other keyword go to each copy's
    :class:`~soccer_marl.envs.single_agent.SingleAgentEnv` (dribble's default opponent is the
    scripted dribbler). ``device`` is where the tensors live.
    """

    def __init__(self, task: str = "racing", num_envs: int = 4, workers: int = 0, seed: int = 0,
                 device: str | torch.device = "cpu", both_seats: int = 0,
                 **env_kwargs: Any) -> None:
        """``both_seats``: the last this many copies (an even number) are seat pairs, which
        :meth:`play_both_seats` turns into the learner against itself, both seats learning."""
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs}")
        if workers < 0:
            raise ValueError(f"workers must be non-negative, got {workers}")
        if both_seats < 0 or both_seats % 2 or both_seats > num_envs:
            raise ValueError(f"both_seats must be an even number of copies up to num_envs "
                             f"({num_envs}), got {both_seats}")
        #: the first (blue) row of each seat pair; the row after it plays red
        self.seat_pairs = tuple(range(num_envs - both_seats, num_envs, 2))
        self.both_seats = False
        self._local: Copies | None = None
        self._memory: shared_memory.SharedMemory | None = None
        # a rollout started and not yet finished: its steps, and its parts once received
        self._pending: tuple[int, list[dict[str, Any]] | None] | None = None
        self._pipes: list[Any] = []
        self._processes: list[Any] = []
        seeds = [seed + i for i in range(num_envs)]
        # One copy for the spaces and the info keys (it also checks the task and the config
        # before any worker starts); it becomes this process's first copy with workers=0.
        probe = SingleAgentEnv(task=task, **env_kwargs)
        self.observation_space = probe.observation_space
        self.action_space = probe.action_space
        self.observation_names = probe.observation_names()
        self.info_keys = tuple(probe.reset(seed=seed)[1])
        self.max_episode_length = probe.env.config.max_steps
        self.task = task
        self.num_envs = num_envs
        self.num_actions = int(self.action_space.shape[0])
        self.device = device
        self.cfg = {"task": task, "num_envs": num_envs, "workers": workers, "seed": seed,
                    **env_kwargs}
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long, device=device)
        self._episodes: deque[dict[str, float]] = deque(maxlen=EPISODE_BUFFER)
        self._terms = [k for k in self.info_keys if k.startswith(PREFIXES["episode"])]
        sizes = {"actions": self.num_actions, "obs": int(self.observation_space.shape[0]),
                 "info": len(self.info_keys)}
        nbytes = Buffers.nbytes(num_envs, sizes)
        if workers == 0:
            self._buffers = Buffers(bytearray(nbytes), num_envs, sizes)
            self._local = Copies(task, seeds, env_kwargs, self.info_keys, self._buffers,
                                  first=probe, pairs=self.seat_pairs)
            self._sizes = [num_envs]  # copies per part: one part here, or one per worker
        else:
            probe.close()
            self._memory = shared_memory.SharedMemory(create=True, size=nbytes)
            self._buffers = Buffers(self._memory.buf, num_envs, sizes)
            groups = _groups(num_envs, min(workers, num_envs), self.seat_pairs)
            self._sizes = [len(g) for g in groups]
            self._start_workers(task, seeds, groups, sizes, env_kwargs)
        self.reset_copies()

    # -- rsl-rl's interface -----------------------------------------------------------------
    def get_observations(self) -> TensorDict:
        return TensorDict({OBSERVATION_GROUP: self._obs}, batch_size=[self.num_envs],
                          device=self.device)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor,
                                                    dict[str, Any]]:
        if self._local is None and not self._pipes:
            raise RuntimeError("the environment is closed")
        a = actions.detach().to("cpu").numpy() if isinstance(actions, torch.Tensor) else \
            np.asarray(actions)
        if a.shape != (self.num_envs, self.num_actions):
            raise ValueError(f"actions must have shape ({self.num_envs}, {self.num_actions}), "
                             f"got {tuple(a.shape)}")
        if not np.isfinite(a).all():
            raise ValueError("actions must be finite (NaN or infinity from the policy?)")
        b = self._buffers
        b.actions[:] = a
        if self._local is not None:
            self._local.step()
        else:
            self._step_workers()
        terms, truncs = b.terms.copy(), b.truncs.copy()
        dones = terms | truncs
        log = self._end_step(dones, [(int(k), b.infos[k]) for k in np.flatnonzero(dones)])
        self._obs = self._to_tensor(b.obs)
        extras: dict[str, Any] = {"time_outs": self._to_tensor(truncs & ~terms), "log": log}
        return (self.get_observations(), self._to_tensor(b.rewards), self._to_tensor(dones),
                extras)

    def rollout(self, actor: torch.nn.Module, num_steps: int, seed: int | None = None
                ) -> Rollout:
        """``num_steps`` steps of every copy, each worker sampling its copies' actions from a
        copy of ``actor`` (an rsl-rl model with an output distribution, as ``PPO.actor``;
        unchanged during the rollout, as in rsl-rl's own loop), the copies auto-resetting as in
        :meth:`step`. ``seed`` seeds worker ``k``'s sampling with ``seed + k`` (None: their
        streams go on; with ``workers=0`` the actor samples from this process's stream).

        The workers sample through a NumPy copy of the actor (:class:`GaussianActor`: the same
        Gaussian, without torch's per-call cost) when it is an rsl-rl Gaussian MLP, through a
        pickled copy of the model otherwise; with ``workers=0`` the model samples here exactly
        as ``PPO.act`` does. :meth:`rollout_start` and :meth:`rollout_finish` are its two
        halves, for a caller with work to do while the workers collect."""
        self.rollout_start(actor, num_steps, seed)
        return self.rollout_finish()

    def rollout_start(self, actor: torch.nn.Module, num_steps: int, seed: int | None = None
                      ) -> None:
        """Start :meth:`rollout` in the workers (a copy of ``actor`` as it is now) and return
        at once; :meth:`rollout_finish` waits for it. Any other command in between first waits
        for the rollout's end. With ``workers=0`` the rollout runs here, before returning."""
        if num_steps < 1:
            raise ValueError(f"num_steps must be at least 1, got {num_steps}")
        if self._pending is not None:
            raise RuntimeError("a rollout is already running: rollout_finish() it first")
        if self._local is not None:
            self._pending = (num_steps, [self._local.rollout(actor, num_steps)])
            return
        copy = GaussianActor.from_model(actor)
        payload = pickle.dumps(actor if copy is None else copy)
        self._send("rollout", [(payload, num_steps, None if seed is None else seed + k)
                               for k in range(len(self._sizes))], spread=True)
        self._pending = (num_steps, None)

    def rollout_finish(self) -> Rollout:
        """The rollout :meth:`rollout_start` started, once every worker has finished it."""
        if self._pending is None:
            raise RuntimeError("no rollout is running: rollout_start() one first")
        self._receive_rollout()
        assert self._pending is not None
        (num_steps, parts), self._pending = self._pending, None
        assert parts is not None
        joined = {key: np.concatenate([p[key] for p in parts], axis=1)
                  for key in ("obs", "actions", "log_probs", "rewards", "terms", "truncs")}
        params = tuple(torch.from_numpy(np.concatenate([p["params"][i] for p in parts], axis=1))
                       for i in range(len(parts[0]["params"])))
        if not np.isfinite(joined["obs"]).all() or not np.isfinite(joined["rewards"]).all():
            raise RuntimeError("the environment returned a non-finite observation or reward")
        terms, truncs = joined["terms"], joined["truncs"]
        dones = terms | truncs
        ended_at: list[list[tuple[int, np.ndarray]]] = [[] for _ in range(num_steps)]
        starts = np.cumsum([0, *self._sizes])
        for start, part in zip(starts, parts, strict=False):
            for t, k, row in part["ended"]:
                ended_at[t].append((int(start + k), row))
        logs = [self._end_step(dones[t], sorted(ended_at[t], key=lambda e: e[0]))
                for t in range(num_steps)]
        self._obs = self._to_tensor(joined["obs"][-1])
        return Rollout(
            observations=torch.from_numpy(joined["obs"]).to(self.device),
            actions=torch.from_numpy(joined["actions"]).to(self.device),
            log_probs=torch.from_numpy(joined["log_probs"]).to(self.device),
            distribution_params=tuple(p.to(self.device) for p in params),
            rewards=torch.from_numpy(joined["rewards"]).to(self.device),
            dones=self._to_tensor(dones), time_outs=self._to_tensor(truncs & ~terms),
            logs=logs)

    # -- episodes, resets, curriculum and closing ---------------------------------------------
    def drain_episodes(self) -> list[dict[str, float]]:
        """The final infos of the episodes finished since the last call (at most
        :data:`EPISODE_BUFFER`, the latest), oldest first."""
        episodes = list(self._episodes)
        self._episodes.clear()
        return episodes

    def reset_copies(self, seed: int | None = None) -> None:
        """Start a new episode in every copy: copy ``i`` seeded ``seed + i`` (None: the
        constructor's seeds, as at the start)."""
        parts = np.cumsum([0, *self._sizes])
        seeds = None if seed is None else [[seed + i for i in range(lo, hi)]
                                           for lo, hi in zip(parts[:-1], parts[1:], strict=True)]
        self._call("reset", seeds)
        self.episode_length_buf.zero_()
        self._obs = self._to_tensor(self._buffers.obs)

    def play_both_seats(self, on: bool = True) -> None:
        """The seat pairs (``both_seats``) play the learner against itself, both seats'
        transitions collected (``on``), or go back to the learner's view; their rows start new
        episodes now (after a running rollout). A no-op without pairs."""
        self._call("play_both_seats", [bool(on)] * len(self._sizes))
        self.both_seats = bool(on) and bool(self.seat_pairs)
        self._obs = self._to_tensor(self._buffers.obs)

    def worker_cpu_seconds(self) -> list[float]:
        """CPU seconds each worker process has used so far (with ``workers=0``: this
        process's), for measuring what collection costs on a busy machine."""
        return [float(t) for t in self._call("cpu_seconds")]

    def set_curriculum(self, curriculum: Any) -> None:
        """Every copy uses (a copy of) ``curriculum`` from its next reset on."""
        self._call("set_curriculum", [curriculum] * len(self._sizes))

    def set_opponent(self, spec: Any, opponent_id: int = NO_ID, *,
                     copies: int | Sequence[int] | None = None, league: bool = False) -> None:
        """``spec`` plays the copies ``copies`` (an index, indices, None: all) from their next
        reset on, their episodes reporting ``opponent_id`` (see
        :meth:`soccer_marl.envs.parallel_env.SoccerEnv.set_opponent`; ``league=True``: the
        curriculum's league member)."""
        if copies is None:
            copies = range(self.num_envs)
        elif isinstance(copies, (int, np.integer)):
            copies = [int(copies)]
        copies = list(copies)
        self.set_opponents([spec] * len(copies), [opponent_id] * len(copies), copies=copies,
                           league=league)

    def set_opponents(self, specs: Sequence[Any], opponent_ids: Sequence[int] | None = None,
                      *, copies: Sequence[int] | None = None, league: bool = False) -> None:
        """Copy ``copies[i]`` (default: copy ``i``) plays ``specs[i]`` with id
        ``opponent_ids[i]`` (default: none) from its next reset on; one message per worker. A
        spec that cannot be built raises ValueError (copies before it may have taken theirs)."""
        copies = list(range(len(specs))) if copies is None else [int(c) for c in copies]
        ids = [NO_ID] * len(specs) if opponent_ids is None else list(opponent_ids)
        if not len(specs) == len(ids) == len(copies):
            raise ValueError(f"specs, opponent_ids and copies must be as long, got "
                             f"{len(specs)}, {len(ids)} and {len(copies)}")
        bad = [c for c in copies if not 0 <= c < self.num_envs]
        if bad:
            raise ValueError(f"copy {bad[0]} out of range: there are {self.num_envs} copies")
        starts = np.cumsum([0, *self._sizes])
        parts: list[list[tuple[int, Any, int, bool]]] = [[] for _ in self._sizes]
        for c, spec, opponent_id in zip(copies, specs, ids, strict=True):
            part = int(np.searchsorted(starts, c, side="right")) - 1
            parts[part].append((c - int(starts[part]), spec, int(opponent_id), league))
        self._call("set_opponents", parts)

    def close(self) -> None:
        """Close the copies and stop the workers."""
        if self._local is not None:
            self._local.close()
            self._local = None
        if self._pipes:  # a running rollout: the workers finish it, then close
            with contextlib.suppress(Exception):
                self._receive_rollout()
        self._pending = None
        for pipe in self._pipes:
            with contextlib.suppress(BrokenPipeError, OSError):
                pipe.send(("close", ()))
        for process in self._processes:
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
        for pipe in self._pipes:
            pipe.close()
        self._pipes, self._processes = [], []
        if self._memory is not None:
            self._buffers = None  # type: ignore[assignment] - the views go before the block
            with contextlib.suppress(BufferError):
                self._memory.close()
            with contextlib.suppress(FileNotFoundError):
                self._memory.unlink()
            self._memory = None

    def __del__(self) -> None:
        # Only builtins here: at interpreter exit the module's globals (contextlib, ...) may
        # already be None. Nothing to do once closed, or when __init__ failed before the
        # attributes existed.
        if (getattr(self, "_local", None) is None and not getattr(self, "_pipes", None)
                and getattr(self, "_memory", None) is None):
            return
        try:  # noqa: SIM105 - contextlib may be gone at interpreter exit
            self.close()
        except Exception:  # noqa: BLE001, S110 - a finaliser must not raise
            pass

    # -- plumbing -----------------------------------------------------------------------------
    def _start_workers(self, task: str, seeds: Sequence[int], groups: Sequence[np.ndarray],
                       sizes: Mapping[str, int], kwargs: Mapping[str, Any]) -> None:
        assert self._memory is not None
        context = multiprocessing.get_context("spawn")
        for rows in groups:
            lo, hi = int(rows[0]), int(rows[-1]) + 1
            pairs = [k - lo for k in self.seat_pairs if lo <= k < hi]
            parent, child = context.Pipe()
            process = context.Process(
                target=worker, daemon=True,
                args=(child, self._memory.name, self.num_envs, slice(lo, hi), dict(sizes), task,
                      seeds[lo:hi], dict(kwargs), self.info_keys, pairs))
            process.start()
            child.close()
            self._pipes.append(parent)
            self._processes.append(process)
        try:
            for pipe in self._pipes:
                self._receive(pipe)
        except BaseException:
            self.close()
            raise

    def _step_workers(self) -> None:
        if not self._pipes:
            raise RuntimeError("the environment is closed")
        self._receive_rollout()  # a running rollout ends first (its parts wait for finish)
        for pipe in self._pipes:
            pipe.send_bytes(STEP)
        errors = []
        for pipe in self._pipes:
            try:
                reply = pipe.recv_bytes()
            except EOFError:
                raise RuntimeError("an environment worker process died") from None
            if reply != DONE:
                errors.append(pickle.loads(reply)[1])
        if errors:
            raise RuntimeError(f"an environment worker failed: {errors[0]}")

    def _call(self, command: str, arguments: Sequence[Any] | None = None,
              spread: bool = False) -> list[Any]:
        """Run ``command`` on every part (this process's copies, or each worker's), part ``k``
        with ``arguments[k]`` if given (``spread``: a tuple of arguments); the parts' results
        in order."""
        if self._local is not None:
            return [getattr(self._local, command)(*self._per_part(arguments, spread)[0])]
        self._receive_rollout()  # the workers answer in order: a running rollout's parts first
        self._send(command, arguments, spread)
        return self._gather()

    def _send(self, command: str, arguments: Sequence[Any] | None = None,
              spread: bool = False) -> None:
        """Send ``command`` to every worker (arguments as :meth:`_call` takes them)."""
        if not self._pipes:
            raise RuntimeError("the environment is closed")
        for pipe, args in zip(self._pipes, self._per_part(arguments, spread), strict=True):
            pipe.send((command, args))

    def _per_part(self, arguments: Sequence[Any] | None, spread: bool) -> list[tuple]:
        return [()] * len(self._sizes) if arguments is None else \
            [tuple(a) if spread else (a,) for a in arguments]

    def _receive_rollout(self) -> None:
        """Receive a started rollout's parts into ``_pending`` if they are still to come (a
        failed rollout is no longer pending)."""
        if self._pending is None or self._pending[1] is not None:
            return
        try:
            self._pending = (self._pending[0], self._gather())
        except BaseException:
            self._pending = None
            raise

    def _gather(self) -> list[Any]:
        """Every worker's reply to the last command, in order."""
        results, failure = [], None
        for pipe in self._pipes:  # every reply is read, so that the next command gets its own
            try:
                results.append(self._receive(pipe))
            except ValueError as exc:
                failure = failure or exc
        if failure is not None:
            raise failure
        return results

    @staticmethod
    def _receive(pipe: Any) -> Any:
        try:
            status, value = pipe.recv()
        except EOFError as exc:
            raise RuntimeError("an environment worker process died") from exc
        if status == "invalid":
            raise ValueError(value)
        if status == "error":
            raise RuntimeError(f"an environment worker failed: {value}")
        return value

    def _to_tensor(self, array: np.ndarray) -> torch.Tensor:
        return torch.tensor(array, dtype=torch.float32, device=self.device)

    def _end_step(self, dones: np.ndarray, ended: Sequence[tuple[int, np.ndarray]]
                  ) -> dict[str, float]:
        """A vector step's bookkeeping: the episodes that ended (``(copy, final info row)``,
        by copy) kept for :meth:`drain_episodes`, the episode lengths; its ``extras["log"]``."""
        episodes = [{**dict(zip(self.info_keys, row.tolist(), strict=True)), "copy": copy}
                    for copy, row in ended]
        self._episodes.extend(episodes)
        self.episode_length_buf += 1
        self.episode_length_buf[torch.from_numpy(dones).to(self.device)] = 0
        return self._episode_log(episodes)

    def _episode_log(self, ended: Sequence[Mapping[str, float]]) -> dict[str, float]:
        """Mean return, length and reward terms and the outcome rates of the episodes that
        just ended."""
        return episode_log(ended, self._terms)
