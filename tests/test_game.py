"""The soccer game task: PettingZoo's battery on a default-built game, a goal in an episode
(the scorer's ``goal``, the other's ``conceded``, the dribble's goal terms), the ball kicked in
where it left the field, the rewards summing to their terms, the goals in the observation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import soccer_marl
from soccer_marl.envs.infos import outcome_name
from soccer_marl.tasks.game import GameConfig, game_layout

STAND = np.zeros(3, dtype=np.float32)


def _game(**config):
    env = soccer_marl.parallel_env(task="game", perception_noise=False, **config)
    env.reset(seed=0)
    return env


def _kick(env, x: float, y: float, velocity: tuple[float, float, float]) -> None:
    """A test's hand-made situation: the robots standing apart, the ball at ``(x, y)`` moving
    with ``velocity`` (tests only; the task itself never sets a velocity)."""
    env.task.arrange([(-2.0, -2.0, 0.0), (-2.0, 2.0, math.pi)], (x, y))
    world = env.task.world
    world.data.qvel[world.ball_qvel:world.ball_qvel + 3] = velocity


def _play(env, steps: int = 30):
    for _ in range(steps):
        _, rewards, terminations, truncations, infos = env.step(
            {a: STAND for a in env.agents})
        if any(terminations.values()) or any(truncations.values()):
            return rewards, infos, True
    return rewards, infos, False


def test_a_default_built_game_passes_pettingzoos_battery():
    env = soccer_marl.parallel_env(task="game")
    parallel_api_test(env, num_cycles=100)
    assert env.observation_space("blue").shape == (game_layout(1).size,)
    env.close()


def test_a_goal_ends_the_episode_for_the_scorer_and_the_conceder():
    env = _game()
    pitch = env.task.pitch
    _kick(env, pitch.half_length - 0.8, 0.2, (3.0, 0.0, 0.0))
    rewards, infos, ended = _play(env)
    assert ended
    assert outcome_name(infos["blue"]) == "goal" and outcome_name(infos["red"]) == "conceded"
    assert infos["blue"]["reward_raw/dribbled"] == 1.0
    assert infos["red"]["reward_raw/opponent_dribbled"] == 1.0
    assert rewards["blue"] > 5 > -5 > rewards["red"]
    for agent, info in infos.items():  # the rewards are the sum of their weighted terms
        terms = sum(v for k, v in info.items() if k.startswith("reward/"))
        assert terms == pytest.approx(rewards[agent], abs=1e-9)
    env.close()


def test_a_ball_past_the_post_is_kicked_in_and_play_goes_on():
    env = _game()
    pitch = env.task.pitch
    y = pitch.goal_width / 2 + 0.5  # wide of the goal: over the goal line, not in
    _kick(env, pitch.half_length - 0.5, y, (3.0, 0.0, 0.0))
    _, infos, ended = _play(env, 20)
    assert not ended and infos["blue"]["ball_respawns"] == 1
    bx, by = env.task.state()[-2:]
    assert bx == pytest.approx(pitch.half_length - GameConfig().kick_in_inset) and by > 0
    assert infos["blue"]["reward_raw/ball_out"] == 0.0  # the kick-in step was earlier
    env.close()


def test_with_ball_out_end_the_episode_ends_as_the_dribbles_does():
    env = _game(ball_out="end")
    pitch = env.task.pitch
    _kick(env, 0.0, pitch.half_width - 0.5, (0.0, 3.0, 0.0))
    _, infos, ended = _play(env, 20)
    assert ended and outcome_name(infos["blue"]) == "ball_out"
    env.close()


def test_the_observation_holds_the_goals_posts_in_the_body_frame():
    env = _game()
    pitch = env.task.pitch
    env.task.arrange([(0.0, 0.0, 0.0), (-2.0, 2.0, math.pi)], (1.0, 0.0))
    obs = {a: env.task.observe(env.task.agents[i]) for i, a in enumerate(env.possible_agents)}
    layout = env.task.layout
    blue = layout.as_dict(obs["blue"])
    half = pitch.goal_width / 2 + pitch.post_radius
    assert blue["attacked_post_left_x"] == pytest.approx(pitch.half_length, abs=0.05)
    assert blue["attacked_post_left_y"] == pytest.approx(half, abs=0.05)
    assert blue["own_post_left_x"] == pytest.approx(-pitch.half_length, abs=0.05)
    assert blue["own_post_left_y"] == pytest.approx(-half, abs=0.05)
    red = layout.as_dict(obs["red"])  # red at (-2, 2) facing -x attacks the goal at -x
    assert red["attacked_post_left_x"] == pytest.approx(pitch.half_length - 2.0, abs=0.1)
    assert red["attacked_post_left_y"] == pytest.approx(half + 2.0, abs=0.1)  # to its left
    env.close()


@pytest.mark.parametrize("change, message", [
    ({"pitch": "robocop"}, "unknown pitch 'robocop'"),
    ({"ball_out": "throw_in"}, r"ball_out: 'throw_in' is not one of \('kick_in', 'end'\)"),
    ({"kick_in_inset": 0.0}, "kick_in_inset must be a positive distance"),
])
def test_bad_game_settings_are_refused_by_name(change, message):
    with pytest.raises(ValueError, match=message):
        soccer_marl.parallel_env(task="game", **change)


def test_the_scripted_player_scores_on_a_frozen_opponent():
    from policies import make_policy
    from soccer_marl import rollout

    env = soccer_marl.parallel_env(task="game", opponent="frozen")
    outcomes = [outcome_name(rollout.play(env, {"blue": make_policy("scripted-player",
                                                                    task="game")},
                                          seed=seed).infos["blue"]) for seed in range(6)]
    env.close()
    assert outcomes.count("goal") >= 4, outcomes


def test_the_scripted_player_falls_back_between_the_ball_and_its_goal():
    from policies import ScriptedPlayer

    env = soccer_marl.parallel_env(task="game", opponent="frozen", perception_noise=False)
    env.reset(seed=0)
    ball = (0.5, 0.5)  # at the frozen opponent's feet: the opponent has it
    env.task.arrange([(2.5, -1.0, 0.0), (0.75, 0.5, math.pi)], ball)
    player = ScriptedPlayer()
    for _ in range(80):
        obs = env.task.observe(0)
        env.step({"blue": player.act(obs)})
    x, y = env.task.state()[:2]
    goal_x = -env.task.pitch.half_length
    assert goal_x < x < ball[0] - 0.5  # it went round to the side of its own goal
    assert abs(y - ball[1]) < 0.6  # on the line from the ball to the goal's middle
    env.close()


def test_a_kick_action_hands_a_kick_to_the_robot_on_the_balls_side():
    env = _game()
    env.task.arrange([(0.0, 0.0, 0.0), (-2.0, 2.0, math.pi)], (0.14, 0.055))  # left foot
    kick = np.array([0.0, 0.0, 0.0, 1.0, 0.0], dtype=np.float32)
    assert env.action_space("blue").contains(kick)
    obs, *_ = env.step({"blue": kick, "red": STAND})  # a walk-only action never kicks
    layout = env.task.layout
    assert obs["blue"][layout.index("kicking")] == 1.0
    assert obs["red"][layout.index("kicking")] == 0.0
    assert env.walkers[0].engine.kick_motion.side == "left"
    _play(env, 40)
    bx, by = env.task.state()[-2:]
    assert bx > 1.0 and abs(by - 0.055) < 0.3
    env.close()


def test_kick_actions_are_checked_and_scaled():
    from soccer_marl.skills import KickSkill

    skill = KickSkill(max_direction=0.5)
    assert skill.command([0.1, 0.0, 0.0], False, "a") == ((0.1, 0.0, 0.0), None)
    assert skill.command([0.1, 0.0, 0.0, -0.2, 0.3], False, "a")[1] is None  # no kick
    assert skill.command([0.0, 0.0, 0.0, 0.7, 0.9], False, "a")[1] == 0.5  # clipped
    assert skill.command([0.0, 0.0, 0.0, 0.7, -0.5], True, "a")[1] == -0.25  # normalized
    with pytest.raises(ValueError, match=r"must have shape \(5,\)"):
        skill.command([0.0, 0.0, 0.0, 1.0], False, "a")
    with pytest.raises(ValueError, match="must be finite"):
        skill.command([0.0, 0.0, 0.0, 1.0, math.nan], False, "a")


def test_a_scripted_team_of_two_scores_without_crowding_the_ball():
    from policies import make_policy
    from soccer_marl import rollout

    env = soccer_marl.parallel_env(task="game", team_size=2, opponent="frozen")
    goals, gaps = 0, []
    for seed in range(3):
        apart = []

        def on_step(_step, apart=apart):
            a, b = env.task.trackers[0], env.task.trackers[1]
            apart.append(math.hypot(a.x - b.x, a.y - b.y))

        episode = rollout.play(env, {a: make_policy("scripted-player", task="game")
                                     for a in env.possible_agents}, seed=seed, on_step=on_step)
        goals += outcome_name(episode.infos["blue_0"]) == "goal"
        gaps.append(float(np.mean(apart)))
    env.close()
    assert goals >= 2 and min(gaps) > 1.0, (goals, gaps)


def test_the_keeper_walks_into_its_goals_mouth_and_stands_there():
    from soccer_marl.world.pitch import pitch_named

    env = soccer_marl.parallel_env(task="game", opponent="keeper", max_steps=400)
    env.reset(seed=3)
    keeper = env.task.trackers[1]  # red keeps the goal at +x
    spot = (pitch_named("1v1").half_length - 0.3, 0.0)
    positions = []
    for _ in range(300):  # 30 s, the learner standing
        _, _, term, trunc, _ = env.step({"blue": STAND})
        assert not (term["blue"] or trunc["blue"])
        positions.append((keeper.x, keeper.y))
    assert math.dist(positions[-1], spot) < 0.25  # in the goal's mouth ...
    assert abs(math.remainder(keeper.yaw - math.pi, math.tau)) < 0.3  # ... facing the field
    assert math.dist(positions[-100], positions[-1]) < 0.03  # ... and standing there
    env.close()


def test_a_default_built_2v2_game_passes_pettingzoos_battery():
    env = soccer_marl.parallel_env(task="game", team_size=2)
    parallel_api_test(env, num_cycles=50)
    assert env.observation_space("blue_0").shape == (game_layout(2).size,)
    env.close()


def test_a_1v1_game_policy_reads_the_posts_and_its_kick_flag_in_a_team_game():
    from policies import make_policy
    from policies.base import DuelView, team_player
    from soccer_marl.tasks.game import GAME_EXTRA, game_duel_view
    from soccer_marl.tasks.observations import DRIBBLE

    layout = game_layout(2)
    learned = make_policy("ppo-soccer", task="game")
    player = team_player(learned, layout)
    assert isinstance(player, DuelView)
    obs = layout.space().sample()
    view = game_duel_view(obs)
    assert view.shape == (game_layout(1).size,)
    assert np.array_equal(view[:DRIBBLE.size], obs[:DRIBBLE.size])
    assert np.array_equal(view[DRIBBLE.size:], obs[-GAME_EXTRA:])
    player.reset()
    learned.reset()
    np.testing.assert_array_equal(player.act(obs), learned.act(view))
    assert team_player(learned, game_layout(1)) is learned


def test_a_2v2_game_plays_in_the_tournament_with_players_of_every_kind(tmp_path, capsys):
    from soccer_marl import cli

    out = tmp_path / "teams.json"
    argv = ["tournament", "scripted-player,ppo-soccer", "keeper,frozen", "--task", "game",
            "--team-size", "2", "--episodes", "2", "--max-steps", "60", "--workers", "1",
            "--no-db", "--json", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    pair = json.loads(out.read_text())["pairs"][0]
    assert pair["task"] == "game" and pair["episodes"] == 2 and "goal_difference" in pair
    assert "goal difference per episode" in capsys.readouterr().out
