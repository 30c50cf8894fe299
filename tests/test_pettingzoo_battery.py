"""PettingZoo's whole test battery on environments built with the defaults, for racing, every
dribble opponent mode and the dribble's matches of teams of two and three: the parallel and
AEC API tests, both seed tests, max_cycles and render.

PettingZoo's own warnings (an agent given no reward, observations outside the space, ...) are
errors here. Two are allowed: ours for the battery's ``reset(options={"options": 1})``, an
option the environment ignores, and the advice to name agents like "player_0" (ours are the
robots' names: racer, blue, red, blue_0, ...).
"""

from __future__ import annotations

from functools import partial
from types import SimpleNamespace

import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
)

import soccer_marl

#: Policy steps per episode the API tests check (200: 1000 walking cycles, unless it ends first).
API_CYCLES = 200
#: Walking cycles the parallel API test must have checked; random racing requests often walk off
#: the start of the track within seconds, so the test is repeated until then (at most 20 runs).
MIN_CYCLES, MAX_RUNS = 1000, 20
#: Steps the seed tests compare between two environments.
SEED_CYCLES = 30

pytestmark = [pytest.mark.filterwarnings("error"),
              pytest.mark.filterwarnings("ignore:unknown reset option"),
              pytest.mark.filterwarnings("ignore:We recommend agents to be named")]


CASES = {
    "racing": {"task": "racing"},
    "dribble-external": {"task": "dribble"},
    "dribble-frozen": {"task": "dribble", "opponent": "frozen"},
    "dribble-scripted": {"task": "dribble", "opponent": "scripted"},
    "dribble-curriculum": {"task": "dribble", "opponent": "curriculum"},
    "dribble-2v2": {"task": "dribble", "team_size": 2},
    "dribble-3v3": {"task": "dribble", "team_size": 3},
    "dribble-2v2-driven": {"task": "dribble", "team_size": 2, "opponent": "scripted",
                           "players": {"blue_1": "frozen"}},
}


@pytest.fixture(params=list(CASES), ids=list(CASES))
def kwargs(request):
    return CASES[request.param]


def test_parallel_api(kwargs):
    env = soccer_marl.parallel_env(**kwargs)
    cycles = [0]
    env.cycle_hook = lambda: cycles.__setitem__(0, cycles[0] + 1)
    for agent in env.possible_agents:
        env.action_space(agent).seed(0)  # the test samples these: make it repeatable
    for _ in range(MAX_RUNS):
        parallel_api_test(env, num_cycles=API_CYCLES)
        if cycles[0] >= MIN_CYCLES:
            break
    assert cycles[0] >= MIN_CYCLES, f"only {cycles[0]} walking cycles in {MAX_RUNS} runs"
    env.close()


def test_aec_api(kwargs):
    env = soccer_marl.env(**kwargs)
    for agent in env.possible_agents:
        env.action_space(agent).seed(1)
    api_test(env, num_cycles=API_CYCLES)
    env.close()


def test_seeds(kwargs):
    parallel_seed_test(partial(soccer_marl.parallel_env, **kwargs), num_cycles=SEED_CYCLES)
    seed_test(partial(soccer_marl.env, **kwargs), num_cycles=SEED_CYCLES)


def test_max_cycles(kwargs):
    module = SimpleNamespace(parallel_env=partial(soccer_marl.parallel_env, **kwargs),
                             env=partial(soccer_marl.env, **kwargs))
    max_cycles_test(module)


def test_render(kwargs):
    def make(render_mode=None):
        return soccer_marl.env(render_mode=render_mode, render={"width": 64, "height": 48},
                               **kwargs)

    render_test(make)
