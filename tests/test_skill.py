"""The walking skill: one conversion from a policy's output to a walking request."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_marl
from soccer_marl.skills import WalkSkill, is_normalized


class Fractions:
    normalized = True

    def reset(self) -> None:
        pass

    def act(self, observation):
        return np.array([0.5, -2.0, 0.25])


class Units:
    def reset(self) -> None:
        pass

    def act(self, observation):
        return np.array([0.45, 0.1, -9.0])


def test_space_units_and_clipping():
    skill = WalkSkill((0.9, 0.4, 5.0))
    assert skill.space(True).high.tolist() == [1.0, 1.0, 1.0]
    assert skill.space(False).high.tolist() == pytest.approx([0.9, 0.4, 5.0])
    assert skill.request([0.5, -2.0, 0.25], True, "x") == pytest.approx((0.45, -0.4, 1.25))
    assert skill.request([2.0, 0.1, -9.0], False, "x") == pytest.approx((0.9, 0.1, -5.0))


def test_a_policy_meets_the_environment_in_its_units():
    skill = WalkSkill((0.9, 0.4, 5.0))
    obs = np.zeros(17)
    assert is_normalized(Fractions()) and not is_normalized(Units())
    assert skill.action_for(Fractions(), obs, normalized=True).tolist() == [0.5, -2.0, 0.25]
    assert skill.action_for(Fractions(), obs, normalized=False).tolist() == pytest.approx(
        [0.45, -0.8, 1.25])
    assert skill.action_for(Units(), obs, normalized=True).tolist() == pytest.approx(
        [0.5, 0.25, -1.8])
    # either way the environment ends with the same request
    assert skill.request(skill.action_for(Units(), obs, True), True, "x") == pytest.approx(
        skill.request(Units().act(obs), False, "x"))


def test_the_internal_opponent_acts_through_the_environments_skill():
    env = soccer_marl.parallel_env(task="dribble", opponent=Fractions(),
                                   action_limits=(0.8, 0.4, 4.0))
    env.reset(seed=0)
    env.step({"blue": np.zeros(3)})
    assert env.walkers[1].engine.request == pytest.approx((0.4, -0.4, 1.0))
    env.close()


def test_a_network_in_physical_units_is_clipped_by_the_environments_limits():
    from policies.networks import NetworkPolicy

    def forward(obs):
        return np.tile(np.array([2.0, -1.0, 9.0], dtype=np.float32), (len(obs), 1))

    units = NetworkPolicy(forward, path="net", file_format="torch", input_size=17,
                          normalized=False)
    fractions = NetworkPolicy(forward, path="net", file_format="torch", input_size=17,
                              normalized=True)
    obs = np.zeros(17, dtype=np.float32)
    assert units.act(obs).tolist() == [2.0, -1.0, 9.0]  # no fixed limits of its own
    assert fractions.act(obs).tolist() == [1.0, -1.0, 1.0]
    wide = WalkSkill((1.2, 0.5, 6.0))
    assert wide.policy_request(units, obs, "net") == pytest.approx((1.2, -0.5, 6.0))
    assert wide.policy_request(fractions, obs, "net") == pytest.approx((1.2, -0.5, 6.0))
