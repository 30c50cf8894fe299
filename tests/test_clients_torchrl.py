"""TorchRL as a client: ``PettingZooWrapper`` over default-built environments, its spec check and
a 200-step rollout that records the outcome and the reward terms, for racing and every dribble
opponent mode."""

from __future__ import annotations

import pytest

torchrl_envs = pytest.importorskip(
    "torchrl.envs", reason="TorchRL is an optional client: pip install -e '.[clients]'")

import torch  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

import soccer_marl  # noqa: E402
from soccer_marl.envs.infos import OUTCOMES, outcome_name  # noqa: E402
from soccer_marl.tasks.rewards import DRIBBLE_TERMS, RACING_TERMS  # noqa: E402

ROLLOUT = 200
SHORT = 60  # policy steps per episode: the rollout sees several episodes end

CASES = {
    "racing": {"task": "racing"},
    "dribble-external": {"task": "dribble", "opponent": "external"},
    "dribble-frozen": {"task": "dribble", "opponent": "frozen"},
    "dribble-scripted": {"task": "dribble", "opponent": "scripted"},
    "dribble-curriculum": {"task": "dribble", "opponent": "curriculum"},
}


@pytest.mark.filterwarnings("ignore:PettingZoo in TorchRL is tested")
@pytest.mark.parametrize("case", list(CASES))
def test_pettingzoo_wrapper_rollout_records_outcomes_and_reward_terms(case):
    kwargs = CASES[case]
    base = soccer_marl.parallel_env(max_steps=SHORT, **kwargs)
    terms = RACING_TERMS if kwargs["task"] == "racing" else DRIBBLE_TERMS
    torch.manual_seed(0)
    env = torchrl_envs.PettingZooWrapper(env=base)
    assert set(env.group_map) == set(base.possible_agents)  # one group per differently named agent
    check_env_specs(env)
    rollout = env.rollout(ROLLOUT, break_when_any_done=False)
    assert rollout.batch_size == torch.Size([ROLLOUT])
    for group in env.group_map:
        info = rollout["next", group, "info"]
        keys = set(info.keys())
        assert {p + t for p in ("reward/", "reward_raw/") for t in terms} <= keys
        assert {"outcome", "episode_steps", "episode_return"} <= keys
        # the weighted terms sum to the reward, step by step
        summed = sum(info["reward/" + term] for term in terms)
        torch.testing.assert_close(summed, rollout["next", group, "reward"].squeeze(-1),
                                   rtol=1e-4, atol=1e-4)
        done = rollout["next", group, "done"].squeeze(-1).flatten()
        codes = info["outcome"].flatten()
        assert done.sum() >= ROLLOUT // SHORT  # several episodes ended ...
        assert (codes[done] > 0).all() and (codes[~done] == 0).all()  # ... with an outcome
        names = {outcome_name(c) for c in codes[done].tolist()}
        assert names <= set(OUTCOMES[1:])
        steps = info["episode_steps"].flatten()[done]
        assert ((steps >= 1) & (steps <= SHORT)).all()
    env.close()
