"""Dribble matches of teams: the roster, observations, outcomes, errors and tournaments."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import soccer_marl
from league.episodes import EpisodeRunner, EpisodeSpec, lineup, team_outcome
from policies import make_policy
from policies.base import DuelView, team_player
from soccer_marl import cli
from soccer_marl.rollout import play
from soccer_marl.tasks.observations import DRIBBLE, duel_view, team_dribble_layout
from soccer_marl.tasks.roster import MAX_TEAM_SIZE, Roster


def test_roster_names_teams_and_their_players():
    assert Roster(1).names == ("blue", "red")
    r = Roster(3)
    assert r.names == ("blue_0", "blue_1", "blue_2", "red_0", "red_1", "red_2")
    assert r.members("red") == (3, 4, 5) and r.signs == (1.0,) * 3 + (-1.0,) * 3
    assert r.teammates(1) == (0, 2) and r.opponents(1) == (3, 4, 5)
    assert r.teammates(3) == (4, 5) and r.opponents(5) == (0, 1, 2)
    assert Roster(1).teammates(0) == () and Roster(1).opponents(0) == (1,)
    for bad in (0, MAX_TEAM_SIZE + 1, 2.0, True, "2"):
        with pytest.raises(ValueError, match="team_size"):
            Roster(bad)
    with pytest.raises(ValueError, match="unknown team"):
        r.members("green")


def test_team_layout_starts_with_the_1v1_view():
    assert team_dribble_layout(1) is DRIBBLE
    layout = team_dribble_layout(3)
    assert layout.size == DRIBBLE.size + 4 * (2 + 3)
    assert layout.names[:DRIBBLE.size] == DRIBBLE.names
    assert layout.names[DRIBBLE.size:DRIBBLE.size + 4] == (
        "teammate_0_x", "teammate_0_y", "teammate_0_yaw", "distance_teammate_0_ball")
    assert layout.names[-1] == "distance_opponent_2_ball"
    assert len(set(layout.names)) == layout.size


@pytest.mark.parametrize("team_size", [2, 3])
def test_team_observations_list_teammates_and_the_nearest_opponent(team_size):
    env = soccer_marl.parallel_env(task="dribble", team_size=team_size)
    n = 2 * team_size
    assert env.possible_agents == list(Roster(team_size).names)
    obs, _ = env.reset(seed=5)
    layout = env.task.layout
    assert env.state().shape == (4 * n + 2,)
    state = env.state()
    ball = state[-2:]
    robots = state[:-2].reshape(n, 4)
    to_ball = np.hypot(*(robots[:, :2] - ball).T)
    for i, agent in enumerate(env.possible_agents):
        o = obs[agent]
        assert o.shape == (layout.size,) and env.observation_space(agent).contains(o)
        assert env.observation_names(agent) == layout.names
        roster = env.task.roster
        opponents = roster.opponents(i)
        nearest = min(opponents, key=lambda j: to_ball[j])
        assert o[DRIBBLE.index("distance_opponent_ball")] == pytest.approx(to_ball[nearest],
                                                                          abs=1e-5)
        assert o[DRIBBLE.index("distance_self_ball")] == pytest.approx(to_ball[i], abs=1e-5)
        for k, j in enumerate(roster.teammates(i)):
            assert o[layout.index(f"distance_teammate_{k}_ball")] == pytest.approx(
                to_ball[j], abs=1e-5)
            dx, dy = robots[j, :2] - robots[i, :2]
            assert math.hypot(o[layout.index(f"teammate_{k}_x")],
                              o[layout.index(f"teammate_{k}_y")]) == pytest.approx(
                math.hypot(dx, dy), abs=1e-5)
        for k, j in enumerate(opponents):
            assert o[layout.index(f"distance_opponent_{k}_ball")] == pytest.approx(
                to_ball[j], abs=1e-5)
        assert np.array_equal(duel_view(o), o[:DRIBBLE.size])
    env.close()


def _judge_all(env):
    env.task.update()
    return [env.task.judge(i, (0.0, 0.0, 0.0)) for i in range(len(env.task.robot_names))]


def test_a_team_dribbles_when_any_of_its_players_gets_the_ball_over_its_line():
    env = soccer_marl.parallel_env(task="dribble", team_size=2)
    env.reset(seed=0)
    task, world = env.task, env.world
    task.arrange([(-2.0, 2.0, 0.0), (3.6, 0.0, 0.0), (0.0, -2.0, math.pi), (-1.0, 2.5, math.pi)],
                 (3.8, 0.0))
    world.place_ball(4.2, 0.0)  # over the +x end line, which blue attacks
    world.forward()
    judged = _judge_all(env)
    assert [j.outcome for j in judged] == ["dribbled", "dribbled", "opponent_dribbled",
                                           "opponent_dribbled"]
    assert [j.raw["dribbled"] for j in judged] == [1.0, 1.0, 0.0, 0.0]
    assert [j.raw["opponent_dribbled"] for j in judged] == [0.0, 0.0, 1.0, 1.0]
    for j in judged:
        assert j.reward == pytest.approx(sum(j.weighted.values()))
    env.close()


def test_a_players_fall_ends_the_match_for_both_teams():
    env = soccer_marl.parallel_env(task="dribble", team_size=3)
    env.reset(seed=1)
    task = env.task
    task.update()
    task._fell = (False, False, False, False, True, False)  # red_1 down
    outcomes = [task._outcome(i, False, False) for i in range(6)]
    assert outcomes == ["opponent_fell"] * 3 + ["teammate_fell", "fell", "teammate_fell"]
    assert team_outcome(outcomes[3:]) == "fell" and team_outcome(outcomes[:3]) == "opponent_fell"
    assert team_outcome(["teammate_out", "out"]) == "out"
    env.close()


def test_team_matches_refuse_curricula_and_changing_opponents():
    for kwargs in ({"opponent": "curriculum"}, {"curriculum": {}},
                   {"league_opponent": "frozen"}):
        with pytest.raises(ValueError, match="a match of teams has no curriculum"):
            soccer_marl.parallel_env(task="dribble", team_size=2, **kwargs)
    env = soccer_marl.parallel_env(task="dribble", team_size=2)
    with pytest.raises(ValueError, match="curriculum plays 1v1"):
        env.reset(options={"curriculum": {}})
    with pytest.raises(ValueError, match="drives its players as built"):
        env.set_opponent("scripted")
    with pytest.raises(ValueError, match="drives its players as built"):
        env.reset(options={"opponent": "scripted"})
    with pytest.raises(ValueError, match="team_size"):
        soccer_marl.parallel_env(task="dribble", team_size=MAX_TEAM_SIZE + 1)
    with pytest.raises(ValueError, match="team_size"):
        soccer_marl.parallel_env(task="racing", team_size=2)


def test_the_environment_drives_the_players_it_is_given():
    env = soccer_marl.parallel_env(task="dribble", team_size=2, opponent="scripted",
                                   players={"blue_1": "frozen"})
    assert env.possible_agents == ["blue_0"]
    assert env.drivers.labels == {"red_0": "scripted", "red_1": "scripted", "blue_1": "frozen"}
    start = {}
    episode = play(env, {"blue_0": make_policy("frozen")}, seed=2, max_steps=80,
                   on_reset=lambda *_: start.setdefault("state", env.state().copy()))
    assert episode.steps == 80
    before, after = (s[:16].reshape(4, 4)[:, :2] for s in (start["state"], env.state()))
    moved = np.hypot(*(after - before).T)
    assert moved[1] < 0.1 and (moved[2:] > 1.0).all()  # blue_1 stands, the reds dribble
    for players, match in (({"green_0": "frozen"}, "unknown player"),
                           ({"blue_0": "frozen", "blue_1": "frozen"}, "at least one"),
                           ({"blue_1": "no-such-policy"}, r"players\['blue_1'\]"),
                           ({"blue_1": 3}, "neither a policy spec"),
                           (["blue_1"], "must be a mapping")):
        with pytest.raises(ValueError, match=match):
            soccer_marl.parallel_env(task="dribble", team_size=2, opponent="scripted",
                                     players=players)
    with pytest.raises(ValueError, match="team_size=2 or 3"):
        soccer_marl.parallel_env(task="dribble", players={"red": "frozen"})
    env.close()


def test_one_learner_in_a_team_is_a_gymnasium_env():
    from gymnasium.utils.env_checker import check_env

    from soccer_marl.envs.single_agent import SingleAgentEnv

    env = SingleAgentEnv(task="dribble", team_size=2, opponent="pursuer",
                         players={"blue_1": "scripted"})
    assert env.agent == "blue_0" and env.observation_space.shape == (29,)
    check_env(env, skip_render_check=True)
    env.close()
    with pytest.raises(ValueError, match="exactly one agent"):
        SingleAgentEnv(task="dribble", team_size=2)


def test_lineups():
    assert lineup("scripted", 3) == ("scripted",) * 3
    assert lineup("scripted, frozen", 2) == ("scripted", "frozen")
    assert lineup("scripted", 1) == ("scripted",)
    for spec, n in (("scripted,frozen", 3), ("scripted,frozen", 1), ("scripted,", 2)):
        with pytest.raises(ValueError, match="lineup"):
            lineup(spec, n)


def test_1v1_policies_read_the_duel_view_in_a_team():
    layout = team_dribble_layout(2)
    learned = make_policy("ppo-dribble", task="dribble")
    player = team_player(learned, layout)
    assert isinstance(player, DuelView) and player.normalized == learned.normalized
    obs = layout.space().sample()
    assert np.array_equal(player.act(obs), learned.act(obs[:DRIBBLE.size]))
    assert team_player(learned, DRIBBLE) is learned


def test_team_episodes_are_reproducible_and_judged_per_team():
    runner = EpisodeRunner({"team_size": 2, "max_steps": 60})
    spec = EpisodeSpec(0, 11, "scripted,ppo-dribble", "frozen", "red")
    first, again = runner.play(spec), runner.play(spec)
    assert first == again
    allowed = {"dribbled", "opponent_dribbled", "ball_out", "fell", "out", "opponent_fell",
               "opponent_out", "time_limit"}
    assert {first.blue_outcome, first.red_outcome} <= allowed
    assert first.end in ("dribble", "ball_out", "fall", "out", "time_limit")
    assert 1 <= first.steps <= 60
    runner.close()


def test_cli_plays_teams_with_scripted_frozen_and_learned_players_on_either_side(tmp_path,
                                                                                   capsys):
    out = tmp_path / "teams.json"
    argv = ["tournament", "scripted,frozen,ppo-dribble", "ppo-dribble,scripted,frozen",
            "--team-size", "3", "--episodes", "2", "--max-steps", "40", "--workers", "1",
            "--db", str(tmp_path / "t.sqlite"), "--json", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "scripted,frozen,ppo-dribble (A) against ppo-dribble,scripted,frozen (B)" in text
    data = json.loads(out.read_text())
    assert data["episodes"] == 2 and data["config"]["env"]["team_size"] == 3
    assert cli.main(["replay", "--db", str(tmp_path / "t.sqlite"), "--episode", "2"]) == 0
    assert "the replay matches the stored episode" in capsys.readouterr().out
    assert cli.main(["tournament", "scripted,frozen", "frozen", "--team-size", "3",
                     "--episodes", "2", "--no-db", "--no-progress"]) == 2
    assert "a team has 3" in capsys.readouterr().err


def test_the_league_leaves_out_tournaments_of_teams(tmp_path):
    from league.registry import Registry, RegistryError
    from league.tournament import TournamentConfig, run
    from league.tournament_import import import_tournament

    db = tmp_path / "t.sqlite"
    config = TournamentConfig(episodes=2, workers=1, env={"team_size": 2, "max_steps": 10},
                              progress=False)
    result = run(["scripted", "frozen"], config, db=db)
    with Registry(tmp_path / "league.sqlite") as registry:
        summary = import_tournament(registry, db, add_missing=True)
        assert summary.tournaments == [] and summary.teams_skipped == [result.tournament_id]
        assert summary.added == 0
        with pytest.raises(RegistryError, match="match of teams"):
            import_tournament(registry, db, [result.tournament_id], add_missing=True)


def test_sb3_trains_one_shared_policy_on_every_seat_through_supersuit():
    supersuit = pytest.importorskip("supersuit")
    sb3 = pytest.importorskip("stable_baselines3")

    env = soccer_marl.parallel_env(task="dribble", team_size=2, max_steps=40)
    venv = supersuit.concat_vec_envs_v1(supersuit.pettingzoo_env_to_vec_env_v1(env), 1,
                                        num_cpus=0, base_class="stable_baselines3")
    assert venv.num_envs == 4 and venv.observation_space.shape == (29,)
    model = sb3.PPO("MlpPolicy", venv, n_steps=32, batch_size=64, verbose=0)
    model.learn(128)
    assert model.num_timesteps >= 128
    venv.close()
