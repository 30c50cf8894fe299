"""Behaviour held bit for bit: digests of fixed-seed trajectories, recorded before a change that
must not alter behaviour (issue 34's restructuring), compared after it.

Each scenario plays fixed-seed episodes and folds into one SHA-256 every step's observations,
rewards, terminations, truncations and outcomes, and the MuJoCo state (``qpos``, ``qvel``) after
the step: racing; the dribble with an external red, with frozen, scripted, curriculum (spawn
levels, stages and the mixture's draws) and league opponents; the shipped policies, racing and in
a head-to-head tournament episode. The recorded digests are ``tests/data/behaviour_digests.json``;
after a change that is *meant* to alter behaviour, record them afresh and say so in the commit::

    python tests/test_behaviour_digests.py --record
"""

from __future__ import annotations

import hashlib
import json
import struct
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

RECORD = Path(__file__).parent / "data" / "behaviour_digests.json"

#: A curriculum that passes its spawn levels and opponent stages within a few hundred steps.
FAST_CURRICULUM = {"mode": "steps", "spawn_steps": [40, 80, 120],
                   "opponent_steps": [60, 120], "opponent_stages": ["frozen", "scripted",
                                                                     "mixture"],
                   "mixture": {"frozen": 1, "scripted": 1, "pursuer": 1, "guard": 1,
                               "random": 1}}


class Digest:
    """A SHA-256 over a canonical encoding of nested values (arrays by dtype, shape and bytes;
    floats by their IEEE bytes; mappings by sorted key)."""

    def __init__(self) -> None:
        self._hash = hashlib.sha256()
        self.steps = 0

    def add(self, value: Any) -> None:
        h = self._hash
        if isinstance(value, dict):
            h.update(b"{")
            for key in sorted(value):
                self.add(str(key))
                self.add(value[key])
            h.update(b"}")
        elif isinstance(value, (list, tuple)):
            h.update(b"[")
            for item in value:
                self.add(item)
            h.update(b"]")
        elif isinstance(value, np.ndarray):
            a = np.ascontiguousarray(value)
            h.update(f"a{a.dtype.str}{a.shape}".encode())
            h.update(a.tobytes())
        elif isinstance(value, (bool, np.bool_)):
            h.update(b"T" if value else b"F")
        elif isinstance(value, (int, np.integer)):
            h.update(f"i{int(value)}".encode())
        elif isinstance(value, (float, np.floating)):
            h.update(b"f" + struct.pack("<d", float(value)))
        elif isinstance(value, str):
            h.update(b"s" + value.encode() + b"\0")
        elif value is None:
            h.update(b"N")
        else:
            raise TypeError(f"cannot digest {type(value).__name__}")

    def hexdigest(self) -> str:
        return self._hash.hexdigest()


def _physics(env: Any) -> list[np.ndarray]:
    data = env.world.data
    return [np.array(data.qpos), np.array(data.qvel)]


def _outcomes(infos: dict[str, Any]) -> dict[str, str]:
    from soccer_marl.envs.infos import outcome_name
    return {agent: outcome_name(info) for agent, info in infos.items()}


def _play(env: Any, act: Callable[[str, np.ndarray], np.ndarray], seed: int,
          steps: int) -> str:
    """``steps`` steps from ``reset(seed)``, resetting unseeded when an episode ends."""
    digest = Digest()
    obs, _ = env.reset(seed=seed)
    digest.add([obs, _physics(env)])
    for _ in range(steps):
        if not env.agents:
            obs, _ = env.reset()
            digest.add([obs, _physics(env)])
        actions = {agent: act(agent, obs[agent]) for agent in env.agents}
        obs, rewards, terms, truncs, infos = env.step(actions)
        digest.add([obs, rewards, terms, truncs, _outcomes(infos), _physics(env)])
    env.close()
    return digest.hexdigest()


def _actors(**policies: Any) -> Callable[[str, np.ndarray], np.ndarray]:
    """An ``act(agent, observation)`` from one policy per agent (actions as the policies give
    them, in physical units unless a policy is ``normalized``)."""
    def act(agent: str, observation: np.ndarray) -> np.ndarray:
        return np.asarray(policies[agent].act(observation), dtype=np.float64)
    return act


def _racing() -> str:
    import soccer_marl
    from policies import RandomActions
    env = soccer_marl.parallel_env(task="racing", max_steps=120)
    return _play(env, _actors(racer=RandomActions(seed=3)), seed=7, steps=260)


def _dribble(opponent: str, steps: int = 260, max_steps: int = 150, **config: Any) -> str:
    import soccer_marl
    from policies import RandomActions, ScriptedDribbler
    env = soccer_marl.parallel_env(task="dribble", opponent=opponent, max_steps=max_steps,
                                   **config)
    return _play(env, _actors(blue=ScriptedDribbler(), red=RandomActions(seed=11)),
                 seed=5, steps=steps)


def _shipped_racing() -> str:
    import soccer_marl
    from policies import make_policy
    env = soccer_marl.parallel_env(task="racing", max_steps=150)
    return _play(env, _actors(racer=make_policy("ppo-racing", task="racing")), seed=2,
                 steps=150)


def _shipped_tournament() -> str:
    from league.episodes import EpisodeRunner, EpisodeSpec
    runner = EpisodeRunner({"max_steps": 200})
    digest = Digest()
    for index, side in enumerate(("blue", "red")):
        spec = EpisodeSpec(index, 40 + index, "ppo-dribble", "scripted", a_side=side)
        result = runner.play(spec, on_step=lambda _: digest.add(_physics(runner.env)))
        digest.add([result.blue_outcome, result.red_outcome, result.steps,
                    result.blue_return, result.red_return])
    runner.close()
    return digest.hexdigest()


def _walking_engine(**params: float) -> str:
    """The walking engine alone (no physics): changing requests (a fifth of them zero, so it
    stops and starts), kicks, noisy percepts; every cycle's targets and walk-frame state."""
    from soccer_marl.walking.engine import WalkingEngine
    from soccer_marl.walking.params import load_walk_params
    engine = WalkingEngine(load_walk_params(**params))
    rng = np.random.default_rng(1)
    digest = Digest()
    for cycle in range(3000):
        if cycle % 37 == 0:
            engine.set_request(*(rng.uniform(-1, 1, 3) * (rng.random() >= 0.2)))
        if cycle % 997 == 500:
            engine.kick("left" if cycle % 2 else "right", 0.2)
        targets = engine.tick(*rng.normal(0, 0.05, 4))
        digest.add([targets, engine.state, engine.steps, tuple(engine.torso),
                    tuple(engine.com), engine.phase_time])
    return digest.hexdigest()


SCENARIOS: dict[str, Callable[[], str]] = {
    "walking-engine": _walking_engine,
    # the sagittal ZMP shift on, and a tilt limit the noisy percepts cross
    "walking-engine-shifted": lambda: _walking_engine(zmp_shift_max=0.02, tilt_slowdown=0.05),
    "racing": _racing,
    "dribble-external": lambda: _dribble("external"),
    "dribble-frozen": lambda: _dribble("frozen"),
    "dribble-scripted": lambda: _dribble("scripted"),
    "dribble-curriculum": lambda: _dribble("curriculum", steps=400, max_steps=50,
                                           curriculum=FAST_CURRICULUM,
                                           advance_curriculum=True),
    "dribble-league": lambda: _dribble("curriculum", league_opponent="ppo-dribble",
                                       curriculum={"opponent_stages": ["league"],
                                                   "opponent_steps": []}),
    "shipped-racing": _shipped_racing,
    "shipped-tournament": _shipped_tournament,
}


def _recorded() -> dict[str, str]:
    return json.loads(RECORD.read_text())["digests"]


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_trajectory_matches_its_recorded_digest(name):
    recorded = _recorded()
    assert name in recorded, f"no recorded digest for {name}: run {Path(__file__).name} --record"
    assert SCENARIOS[name]() == recorded[name], (
        f"{name}: the fixed-seed trajectory changed; if that is meant, record the digests "
        f"afresh (python tests/test_behaviour_digests.py --record) and say why in the commit")


def test_the_digest_sees_a_one_bit_change():
    a, b = Digest(), Digest()
    a.add([np.array([1.0, 2.0]), {"x": 0.5}])
    b.add([np.array([1.0, np.nextafter(2.0, 3.0)]), {"x": 0.5}])
    assert a.hexdigest() != b.hexdigest()


def _record() -> Iterator[tuple[str, str]]:
    for name, scenario in SCENARIOS.items():
        yield name, scenario()


if __name__ == "__main__":
    if sys.argv[1:] != ["--record"]:
        sys.exit(f"usage: python {sys.argv[0]} --record")
    import platform
    import subprocess

    import mujoco
    digests = dict(_record())
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=Path(__file__).parent).stdout.strip()
    RECORD.parent.mkdir(exist_ok=True)
    tmp = RECORD.with_suffix(".tmp")
    tmp.write_text(json.dumps({"command": "python tests/test_behaviour_digests.py --record",
                               "commit": commit, "mujoco": mujoco.__version__,
                               "numpy": np.__version__, "machine": platform.machine(),
                               "digests": digests}, indent=2) + "\n")
    tmp.replace(RECORD)
    for name, value in digests.items():
        print(f"{name:20s} {value}")
