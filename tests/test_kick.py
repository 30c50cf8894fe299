"""The kick: the walking engine hands over to it when standing (after stopping a walk) and takes
the robot back; a standing Nao kicks a ball ahead without falling; bad settings are refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soccer_marl.walking.engine import WalkingEngine
from soccer_marl.walking.kick import KickParams
from soccer_marl.walking.params import load_walk_params
from soccer_marl.walking.walker import Walker, WalkerTeam
from soccer_marl.world.perception import PerceptionConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World

CYCLES = round(KickParams().duration / 0.02)


def test_the_engine_stops_walking_kicks_and_walks_on():
    engine = WalkingEngine(load_walk_params())
    engine.set_request(0.4, 0.0, 0.0)
    for _ in range(20):
        engine.tick()
    assert engine.state == "walking"
    engine.kick("right")
    states = []
    for _ in range(CYCLES + 200):
        engine.tick()
        states.append(engine.state)
    first = states.index("kicking")
    assert states[0] == "walking" and states[first - 1] == "standing"  # it stopped first
    last = len(states) - 1 - states[::-1].index("kicking")
    assert abs((last - first + 1) - CYCLES) <= 1  # the whole motion, once
    assert "kicking" not in states[last + 1:]
    assert states[-1] == "walking"  # the request stands: it walks on
    assert not engine.kicking


def test_a_kick_asked_during_a_kick_is_ignored_and_bad_ones_are_refused():
    engine = WalkingEngine(load_walk_params())
    engine.kick("left")
    engine.tick()
    assert engine.state == "kicking"
    engine.kick("right")  # ignored: one kick at a time
    for _ in range(CYCLES + 5):
        engine.tick()
    assert engine.state == "standing" and not engine.kicking
    with pytest.raises(ValueError, match="kick side must be 'left' or 'right'"):
        engine.kick("middle")
    with pytest.raises(ValueError, match="kick direction must be finite"):
        engine.kick("left", math.nan)
    with pytest.raises(ValueError, match="kick swing_time must be positive"):
        KickParams(swing_time=0.0).validate()
    with pytest.raises(ValueError, match="kick_height must not exceed lift_height"):
        KickParams(kick_height=0.2).validate()


@pytest.mark.parametrize("side, y", [("right", -0.055), ("left", 0.055)])
def test_a_standing_nao_kicks_the_ball_ahead_without_falling(side, y):
    world = World(SceneSpec(robots=(RobotSpec("nao"),), arena="none"))
    walker = Walker(world, 0, load_walk_params(), PerceptionConfig(noise=True),
                    np.random.default_rng(0))
    team = WalkerTeam([walker])
    walker.place(0.0, 0.0, 0.0)
    world.place_ball(0.14, y)
    world.forward()
    team.run(30)
    walker.engine.kick(side)
    lowest = math.inf
    torso = world.robots[0].root_qpos + 2
    for _ in range(CYCLES + 100):
        team.run(1)
        lowest = min(lowest, world.data.qpos[torso])
    ball = world.data.qpos[world.ball_qpos:world.ball_qpos + 2]
    assert lowest > 0.25  # never near a fall
    assert walker.engine.state == "standing"
    assert ball[0] - 0.14 > 1.0 and abs(math.degrees(math.atan2(ball[1] - y, ball[0] - 0.14))) < 20


def test_the_kick_benchmark_kicks_from_the_approach_and_judges_the_aims(tmp_path):
    import json

    from soccer_marl import cli

    out = tmp_path / "kick.json"
    assert cli.main(["bench", "kick", "--kicks", "2", "--workers", "1", "--no-progress",
                     "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    summary = result["summary"]
    assert summary["trials"] == 2 and summary["kicks"] + summary["approach_failures"] == 2
    assert summary["kicks"] >= 1 and summary["median_distance_m"] > 0.3
    assert set(summary["aims"]) == {"median_distance_m", "median_direction_error_deg",
                                    "fall_rate"}
    assert "bench kick" in result["command"]


def test_a_tiny_kick_tuning_writes_a_loadable_kick(tmp_path):
    from soccer_marl.kick_tuning import BOUNDS, KickTuneConfig, from_unit, to_unit, tune
    from soccer_marl.walking.kick import load_kick_params

    base = load_kick_params()
    assert base == KickParams()  # the shipped kick is the code defaults
    np.testing.assert_allclose(from_unit(to_unit(base), base).reach, base.reach)
    assert len(to_unit(base)) == len(BOUNDS)
    out = tmp_path / "kick.yaml"
    best, score = tune(base, out, KickTuneConfig(generations=1, popsize=2, kicks=1, workers=1,
                                                 final_seeds=1))
    assert load_kick_params(str(out)) == best and math.isfinite(score)
    assert "CMA-ES tuned kick" in out.read_text()


def test_the_kick_benchmark_measures_the_kicks_swing_not_the_approach():
    from soccer_marl.bench.kick import trial

    # the scripted player sets the kick up standing behind the ball: the ball goes as far as
    # the swing sends it, and a kick that only lifts the foot and puts it back sends it nowhere
    kicked = trial(2)
    lifted = trial(2, params=KickParams(retract=0.0, reach=0.0))
    assert kicked["lined_up"] and lifted["lined_up"]
    assert kicked["distance_m"] > 1.0 and lifted["distance_m"] < 0.2


def test_the_scripted_player_sets_the_kick_up_before_kicking():
    import soccer_marl
    from policies.game_player import PlayerConfig, ScriptedPlayer

    env = soccer_marl.parallel_env(task="game", opponent="frozen")
    env.reset(seed=0)
    player, c = ScriptedPlayer(), PlayerConfig()
    env.task.arrange([(2.0, 0.0, 0.0), (-4.0, 2.5, 0.0)], (2.4, 0.06))
    obs, *_ = env.step({"blue": np.zeros(5, dtype=np.float32)})
    action = player.act(obs["blue"])  # the ball 0.4 m ahead, the goal faced: walk up slowly
    assert action[3] <= 0.0 and 0 < action[0] <= c.setup_speed  # no kick yet
    env.task.arrange([(2.0, 0.0, 0.0), (-4.0, 2.5, 0.0)], (2.0 + c.kick_ahead, c.kick_foot))
    for _ in range(10):  # settled, standing still
        obs, *_ = env.step({"blue": np.zeros(5, dtype=np.float32)})
    assert player.act(obs["blue"])[3] > 0  # standing at the spot: kick
    env.close()
