"""One episode driver and one cycle loop: what steps an environment or a world, and where."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import soccer_marl
from policies import Frozen, ScriptedDribbler
from soccer_marl.rollout import Stepper, play

REPO = Path(__file__).resolve().parent.parent
#: The only places that step an environment (``env.step(``) or a world (``step_cycle()``)
#: in a loop of their own, and why. Everything else plays through ``soccer_marl.rollout``
#: and ``WalkerTeam.run``.
STEPPERS = {
    "soccer_marl/rollout.py": "the episode driver and the benches' stepper",
    "soccer_marl/walking/walker.py": "WalkerTeam.run, the cycle loop",
    "soccer_marl/envs/single_agent.py": "the Gymnasium view: one step of the parallel env",
    "soccer_marl/walking/trials.py": "the walking trials time the engine inside the cycle",
    "soccer_marl/demo.py": "walkers ticked one by one (its output depends on that order)",
    "benchmarks/collection.py": "the rsl-rl VecEnv stepped as rsl-rl's runner steps it",
    "benchmarks/external.py": "SuperSuit's vector env, stepped as its users do",
}
STEP = re.compile(r"\benv\.step\(|\.step_cycle\(\)")


def test_only_the_listed_modules_step_an_environment_or_a_world():
    found = set()
    for root in ("soccer_marl", "league", "policies", "benchmarks"):
        for path in (REPO / root).rglob("*.py"):
            text = path.read_text()
            if any(STEP.search(line) and not line.lstrip().startswith(("def ", "#"))
                   for line in text.splitlines()):
                found.add(path.relative_to(REPO).as_posix())
    assert found - set(STEPPERS) == set(), "step through soccer_marl.rollout instead"
    assert set(STEPPERS) - found == set(), "no longer a stepper: take it off the list"


def test_play_runs_an_episode_to_its_end_with_the_hooks():
    env = soccer_marl.parallel_env(task="dribble", opponent="external", max_steps=30)
    seen: dict[str, int] = {"resets": 0, "steps": 0}
    episode = play(env, {"blue": ScriptedDribbler(), "red": Frozen()}, seed=3,
                   on_reset=lambda obs, infos: seen.__setitem__("resets", seen["resets"] + 1),
                   on_step=lambda step: seen.__setitem__("steps", seen["steps"] + 1))
    assert episode.ended and not env.agents
    assert seen == {"resets": 1, "steps": episode.steps} and 0 < episode.steps <= 30
    assert set(episode.returns) == {"blue", "red"}
    assert episode.infos["blue"]["episode_steps"] == episode.steps
    assert episode.returns["blue"] == pytest.approx(episode.infos["blue"]["episode_return"])
    stopped = play(env, {"blue": ScriptedDribbler(), "red": Frozen()}, seed=3, max_steps=5)
    assert stopped.steps == 5 and not stopped.ended
    with pytest.raises(ValueError, match=r"no policy for agent\(s\) \['red'\]"):
        play(env, {"blue": Frozen()})
    env.close()


def test_the_stepper_goes_on_across_episodes():
    env = soccer_marl.parallel_env(task="racing", max_steps=4)
    stepper = Stepper(env, {"racer": Frozen()}, seed=0)
    stepper.run(10)
    assert stepper.resets == 2  # episodes of 4 steps: 4 + 4 + 2
    step = stepper.step()
    assert isinstance(step.observations["racer"], np.ndarray)
    env.close()


def test_step_on_resets_a_copy_when_its_episode_ends():
    from soccer_marl.envs.single_agent import SingleAgentEnv
    from soccer_marl.rollout import step_on

    env = SingleAgentEnv(task="racing", max_steps=3)
    first, _ = env.reset(seed=0)
    flags = []
    for _ in range(3):
        obs, reward, terminated, truncated, info = step_on(env, np.array([0.9, 0.0, 0.0]))
        flags.append((terminated, truncated))
    assert flags == [(False, False), (False, False), (False, True)]
    assert info["episode_steps"] == 3  # the ended episode's final info ...
    assert abs(obs[0]) < 0.05 and abs(obs[0] - first[0]) < 0.05  # ... beside the next's start
    env.close()
