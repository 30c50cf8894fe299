"""Tournaments: the policy interface, balancing, M and its interval, determinism, replay, CLI."""

from __future__ import annotations

import json
import math
import sqlite3

import numpy as np
import pytest

from league.db import EpisodeDB
from league.episodes import EpisodeResult, EpisodeSpec
from league.replay import replay
from league.stats import MATCH_COLUMNS, MatchStats, format_crosstable, format_match, wilson_interval
from league.tournament import TournamentConfig, TournamentResult, pair_seeds, run, schedule
from policies import BUILT_IN, make_policy, policy_entry
from soccer_marl import cli
from soccer_marl.skills import KickSkill
from soccer_marl.tasks.game import game_layout
from soccer_marl.tasks.observations import DRIBBLE, RACING
from soccer_marl.walking.params import REQUEST_LIMITS

SHORT = {"max_steps": 40}  # episodes of at most 4 simulated seconds


@pytest.mark.parametrize("name", BUILT_IN)
def test_every_built_in_policy_keeps_the_interface(name):
    policy = make_policy(name, seed=3)
    walk = np.ones(3) if getattr(policy, "normalized", False) else np.array(REQUEST_LIMITS)
    layouts = {"dribble": DRIBBLE, "racing": RACING, "game": game_layout(1)}
    for task in policy_entry(name).tasks:
        layout = layouts[task]
        obs = np.stack([layout.space().sample() for _ in range(16)])
        policy.reset()
        one = np.asarray(policy.act(obs[0]))
        batch = np.asarray(policy.act_batch(obs))
        n = len(one)  # the game's actions may carry a kick: (ux, uy, utheta, kick, direction)
        assert n in ((3, 5) if task == "game" else (3,)) and batch.shape == (16, n)
        limits = np.append(walk, (1.0, KickSkill().max_direction))[:n]
        for actions in (one[None], batch):
            assert np.isfinite(actions).all()
            assert (np.abs(actions) <= limits + 1e-6).all()
    first = layouts[policy_entry(name).tasks[0]]
    assert policy.act_batch(np.zeros((0, first.size))).shape[0] == 0


def test_wilson_interval_against_hand_computed_values():
    # The bounds are the roots p of (p - k/n)^2 = z^2 p (1 - p) / n, z = 1.959964, worked out
    # by hand with the quadratic formula: for 8 of 10, 1.384146 p^2 - 1.984146 p + 0.64 = 0.
    cases = {(8, 10): (0.490162, 0.943318), (0, 10): (0.0, 0.277533),
             (10, 10): (0.722467, 1.0), (250, 500): (0.456341, 0.543659),
             (45, 100): (0.356145, 0.547554)}
    for (k, n), expected in cases.items():
        assert wilson_interval(k, n) == pytest.approx(expected, abs=1e-6), (k, n)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0  # exactly
    assert wilson_interval(0, 0) is None
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def _result(index: int, a_side: str, blue: str, red: str, steps: int) -> EpisodeResult:
    return EpisodeResult(EpisodeSpec(index, index // 2, "A", "B", a_side), blue, red, steps,
                         steps / 10, 0.0, 0.0)


def test_match_stats_count_each_side():
    results = [_result(0, "blue", "dribbled", "opponent_dribbled", 100),   # A as blue
               _result(1, "red", "dribbled", "opponent_dribbled", 300),    # B as blue
               _result(2, "blue", "opponent_dribbled", "dribbled", 200),   # B as red
               _result(3, "red", "opponent_dribbled", "dribbled", 150),    # A as red
               _result(4, "blue", "fell", "opponent_fell", 20),            # A fell
               _result(5, "red", "time_limit", "time_limit", 3000),
               _result(6, "blue", "ball_out", "ball_out", 50),
               _result(7, "red", "out", "opponent_out", 70)]               # B (blue) left
    s = MatchStats.from_results("A", "B", results)
    assert (s.a.dribbles, s.b.dribbles, s.decisive) == (2, 2, 4)
    assert s.m == 0.5 and (s.ci_low, s.ci_high) == pytest.approx(wilson_interval(2, 4))
    assert s.a.mean_dribble_steps == 125 and s.b.mean_dribble_steps == 250
    assert s.a.mean_dribble_seconds == pytest.approx(12.5)
    assert (s.a.falls, s.b.falls, s.a.outs, s.b.outs) == (1, 0, 0, 1)
    assert (s.time_outs, s.ball_outs, s.falls, s.outs) == (1, 1, 1, 1)
    assert (s.blue_dribbles, s.red_dribbles) == (2, 2)
    table = format_match(s)
    assert "50.0%" in table and "1 time-outs" in table
    d = s.to_dict()
    assert d["decisive"] == 4 and d["time_out_rate"] == pytest.approx(1 / 8)
    cross = format_crosstable(["A", "B"], {("A", "B"): s})
    assert cross.count("50.0%") == 4


def test_match_stats_give_the_per_episode_figures():
    # 8 episodes, one of each end but the dribble, which 4 have: each rate is a share of all 8
    results = [_result(0, "blue", "dribbled", "opponent_dribbled", 100),   # A as blue
               _result(1, "red", "dribbled", "opponent_dribbled", 300),    # B as blue
               _result(2, "blue", "dribbled", "opponent_dribbled", 200),   # A as blue
               _result(3, "red", "fell", "fell", 150),                     # both fell
               _result(4, "blue", "fell", "opponent_fell", 20),            # A (blue) fell
               _result(5, "red", "time_limit", "time_limit", 3000),
               _result(6, "blue", "ball_out", "ball_out", 50),
               _result(7, "red", "out", "opponent_out", 70)]               # B (blue) left
    s = MatchStats.from_results("A", "B", results)
    a, b = s.a, s.b
    assert (a.episodes, b.episodes, a.dribbles, b.dribbles) == (8, 8, 2, 1)
    assert a.dribble_rate == 2 / 8 and b.dribble_rate == 1 / 8
    # Wilson's bounds for 2 of 8 and 1 of 8, worked out by hand as in the test above
    assert (a.dribble_rate_ci_low, a.dribble_rate_ci_high) == pytest.approx(
        (0.071479, 0.590725), abs=1e-6)
    assert b.dribble_rate_ci == pytest.approx((0.022417, 0.470888), abs=1e-6)
    assert (a.fall_rate, b.fall_rate, a.out_rate, b.out_rate) == (2 / 8, 1 / 8, 0.0, 1 / 8)
    assert (s.time_out_rate, s.ball_out_rate, s.fall_rate, s.out_rate) == (1 / 8, 1 / 8, 2 / 8,
                                                                           1 / 8)
    assert s.decisive_rate == 3 / 8
    # the paper's M stays: decisive episodes only
    assert s.m == pytest.approx(2 / 3) and (s.ci_low, s.ci_high) == pytest.approx(
        wilson_interval(2, 3))

    d = json.loads(json.dumps(s.to_dict()))
    for key in ("m", "ci_low", "ci_high", "decisive", "time_outs", "ball_outs", "falls", "outs",
                "blue_dribbles", "red_dribbles"):  # the keys other code reads stay
        assert key in d, key
    assert (d["decisive_rate"], d["time_out_rate"], d["fall_rate"], d["out_rate"],
            d["ball_out_rate"]) == (3 / 8, 1 / 8, 2 / 8, 1 / 8, 1 / 8)
    assert d["a"]["dribble_rate"] == 2 / 8 and d["b"]["dribble_rate"] == 1 / 8
    assert (d["a"]["dribble_rate_ci_low"], d["a"]["dribble_rate_ci_high"]) == pytest.approx(
        wilson_interval(2, 8))
    assert (d["b"]["dribble_rate_ci_low"], d["b"]["dribble_rate_ci_high"]) == pytest.approx(
        wilson_interval(1, 8))
    assert (d["a"]["fall_rate"], d["b"]["fall_rate"], d["a"]["out_rate"], d["b"]["out_rate"]) \
        == (2 / 8, 1 / 8, 0.0, 1 / 8)
    assert d["a"]["dribbles"] == 2 and d["a"]["falls"] == 2 and d["b"]["outs"] == 1

    table = format_match(s)
    header = table.splitlines()[0]
    for column in MATCH_COLUMNS:
        assert column in header, column
    assert "paper's M (decisive only)" in header and "dribbles (share of all) [95% CI]" in header
    rows = table.splitlines()
    assert "2 (25.0%) [7.1%, 59.1%]" in rows[2] and "66.7% [" in rows[2]
    assert "1 (12.5%) [2.2%, 47.1%]" in rows[3] and "33.3% [" in rows[3]
    assert "2 (25.0%)" in rows[2].split("]", 1)[1]  # A's falls
    footer = " ".join(rows[4:])
    assert "3 decisive (37.5%)" in footer and "1 time-outs (12.5%)" in footer
    assert "2 ended by a fall (25.0%)" in footer and "1 by a robot out of the area (12.5%)" \
        in footer and "1 by the ball over a side line (12.5%)" in footer
    assert max(len(line) for line in rows[4:]) <= 100


def test_the_crosstables_give_m_and_the_dribble_rate():
    ab = MatchStats.from_results("A", "B", [
        _result(0, "blue", "dribbled", "opponent_dribbled", 100),   # A
        _result(1, "red", "time_limit", "time_limit", 3000),
        _result(2, "blue", "ball_out", "ball_out", 50),
        _result(3, "red", "dribbled", "opponent_dribbled", 300)])   # B
    ac = MatchStats.from_results("A", "C", [
        _result(0, "blue", "dribbled", "opponent_dribbled", 100),   # A
        _result(1, "red", "opponent_dribbled", "dribbled", 300),    # A
        _result(2, "blue", "fell", "opponent_fell", 20),
        _result(3, "red", "fell", "opponent_fell", 20)])
    pairs = {("A", "B"): ab, ("A", "C"): ac}
    result = TournamentResult("round_robin", ["A", "B", "C"], TournamentConfig(episodes=4),
                              [], pairs, 1.0)
    assert result.crosstable() == {"A": {"B": 0.5, "C": 1.0}, "B": {"A": 0.5},
                                   "C": {"A": 0.0}}
    assert result.dribble_rate_crosstable() == {"A": {"B": 0.25, "C": 0.5}, "B": {"A": 0.25},
                                                "C": {"A": 0.0}}
    data = json.loads(json.dumps(result.to_dict()))
    assert data["crosstable"]["A"]["C"] == 1.0
    assert data["dribble_rate_crosstable"]["A"] == {"B": 0.25, "C": 0.5}
    text = format_crosstable(["A", "B"], {("A", "B"): ab})
    m_table, rate_table = text.split("\n\n")
    assert "paper's M (row vs column), decisive only" in m_table
    assert m_table.count("50.0%") == 4
    assert "dribble rate (row vs column), of all episodes" in rate_table
    assert rate_table.count("25.0%") == 4
    assert "\n\n" not in format_crosstable(["A", "B"], {("A", "B"): ab}, dribble_rate=False)


def test_schedule_balances_sides_and_spawns():
    config = TournamentConfig(episodes=6, seed=11)
    specs = schedule([("scripted", "frozen"), ("scripted", "straight")], config)
    assert [s.index for s in specs] == list(range(12))
    seeds = pair_seeds(11, 3)
    assert len(set(seeds)) == 3 and pair_seeds(11, 3) == seeds and pair_seeds(12, 3) != seeds
    for pair in (specs[:6], specs[6:]):
        assert [s.seed for s in pair] == [seeds[0], seeds[0], seeds[1], seeds[1], seeds[2],
                                          seeds[2]]
        assert [s.a_side for s in pair] == ["blue", "red"] * 3
    assert specs[1].blue == "frozen" and specs[1].red == "scripted"
    with pytest.raises(ValueError, match="even"):
        TournamentConfig(episodes=5).validate()


def test_the_same_seed_gives_the_same_tournament_with_any_worker_count():
    one = run(["scripted", "random"], TournamentConfig(episodes=4, seed=5, env=SHORT,
                                                         progress=False))
    two = run(["scripted", "random"], TournamentConfig(episodes=4, seed=5, workers=2,
                                                         env=SHORT, progress=False))
    assert one.results == two.results
    assert one.stats == two.stats
    other = run(["scripted", "random"], TournamentConfig(episodes=4, seed=6, env=SHORT,
                                                           progress=False))
    assert [r.blue_return for r in other.results] != [r.blue_return for r in one.results]


def test_replay_gives_the_stored_outcome(tmp_path):
    path = tmp_path / "t.sqlite"
    with EpisodeDB(path) as db:
        result = run(["scripted", "frozen"], TournamentConfig(episodes=2, seed=3, env=SHORT,
                                                              progress=False), db=db)
        ids = db.episode_ids(result.tournament_id)
        assert db.episodes(result.tournament_id) == result.results
    r = replay(path, ids[1])
    assert r.matches and r.replayed == r.stored == result.results[1]
    with sqlite3.connect(path) as conn:  # tamper with the stored outcome: replay must notice
        conn.execute("UPDATE episodes SET steps = steps - 1 WHERE id = ?", (ids[1],))
    assert not replay(path, ids[1]).matches
    assert cli.main(["replay", "--db", str(path), "--episode", str(ids[1])]) == 1


def test_replay_records_a_video(tmp_path):
    path = tmp_path / "t.sqlite"
    with EpisodeDB(path) as db:
        run(["scripted", "frozen"], TournamentConfig(episodes=2, env={"max_steps": 5},
                                                     progress=False), db=db)
    out = tmp_path / "episode.gif"
    argv = ["replay", "--db", str(path), "--episode", "1", "--video", str(out), "--fps", "10",
            "--width", "64", "--height", "48"]
    assert cli.main(argv) == 0
    assert out.stat().st_size > 0


def test_cli_match_writes_json_and_the_database(tmp_path, capsys):
    db, out = tmp_path / "t.sqlite", tmp_path / "t.json"
    argv = ["tournament", "scripted", "frozen", "--episodes", "2", "--workers", "1",
            "--max-steps", "30", "--seed", "4", "--db", str(db), "--json", str(out),
            "--no-progress"]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "paper's M (decisive only)" in text and "scripted (A) against frozen (B)" in text
    assert "dribbles (share of all) [95% CI]" in text
    data = json.loads(out.read_text())
    assert data["kind"] == "match" and data["episodes"] == 2
    assert data["command"] == "soccer-marl " + " ".join(argv)
    pair = data["pairs"][0]
    assert (pair["a"]["policy"], pair["b"]["policy"]) == ("scripted", "frozen")
    assert pair["episodes"] == 2 and "ci_low" in pair and "machine" in data
    assert {"dribble_rate", "dribble_rate_ci_low", "dribble_rate_ci_high", "fall_rate",
            "out_rate"} <= set(pair["a"]) and "ball_out_rate" in pair
    with EpisodeDB(db) as opened:
        (t,) = opened.tournaments()
        assert t["config"]["env"] == {"max_steps": 30} and t["finished"]
        assert len(opened.episodes(t["id"])) == 2


def test_cli_round_robin_prints_a_crosstable(tmp_path, capsys):
    out = tmp_path / "rr.json"
    argv = ["tournament", "--round-robin", "frozen", "scripted", "straight", "--episodes", "2",
            "--workers", "1", "--max-steps", "10", "--no-db", "--no-progress", "--json", str(out)]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "M (row vs column)" in text and text.count("(A) against") == 3
    assert "dribble rate (row vs column)" in text
    data = json.loads(out.read_text())
    assert data["kind"] == "round_robin" and len(data["pairs"]) == 3 and data["episodes"] == 6
    assert set(data["crosstable"]) == {"frozen", "scripted", "straight"}
    assert set(data["dribble_rate_crosstable"]) == {"frozen", "scripted", "straight"}


@pytest.mark.parametrize(("argv", "message"), [
    (["tournament", "scripted", "wizard"], "unknown policy 'wizard'"),
    (["tournament", "scripted"], "needs two policies"),
    (["tournament", "scripted", "frozen", "--episodes", "3"], "even"),
    (["tournament", "scripted", "frozen", "--workers", "0"], "workers"),
    (["tournament", "a", "b", "--round-robin", "c", "d"], "not both"),
    (["tournament", "--round-robin", "frozen", "frozen"], "distinct"),
    (["tournament", "scripted", "policies:Nothing"], "cannot load"),
    (["tournament", "scripted", "runs/missing/model_100.pt"], "not found"),
])
def test_cli_refuses_bad_arguments(tmp_path, capsys, argv, message):
    assert cli.main([*argv, "--db", str(tmp_path / "t.sqlite"), "--no-progress"]) == 2
    assert message in capsys.readouterr().err


def test_cli_refuses_a_file_that_is_not_a_policy(tmp_path, capsys):
    bad = tmp_path / "notes.pt"
    bad.write_text("not a checkpoint")
    argv = ["tournament", "scripted", str(bad), "--no-db", "--no-progress"]
    assert cli.main(argv) == 2
    assert str(bad) in capsys.readouterr().err


def test_cli_replay_of_a_missing_episode(tmp_path, capsys):
    assert cli.main(["replay", "--db", str(tmp_path / "none.sqlite"), "--episode", "1"]) == 2
    assert "no episode database" in capsys.readouterr().err
    with EpisodeDB(tmp_path / "t.sqlite"):
        pass
    assert cli.main(["replay", "--db", str(tmp_path / "t.sqlite"), "--episode", "4"]) == 2
    assert "no episode 4" in capsys.readouterr().err


def test_normalized_policies_are_scaled_to_the_limits():
    from league.episodes import EpisodeRunner

    class HalfForward:
        normalized = True

        def reset(self) -> None:
            pass

        def act(self, observation):
            return np.array([0.5, 0.0, 0.0])

    runner = EpisodeRunner(SHORT)
    env = runner.env  # the tournament's environment takes m/s and rad/s
    assert not env.config.normalized_actions
    action = env.skill.action_for(HalfForward(), np.zeros(DRIBBLE.size), normalized=False)
    assert action.tolist() == pytest.approx([0.5 * REQUEST_LIMITS[0], 0.0, 0.0])
    frozen = env.skill.action_for(make_policy("frozen"), np.zeros(DRIBBLE.size), False)
    assert math.isclose(frozen[0], 0.0)
    runner.close()


def test_a_policy_against_itself_is_named_as_a_and_b():
    results = [_result(0, "blue", "dribbled", "opponent_dribbled", 100),
               _result(1, "red", "dribbled", "opponent_dribbled", 300)]
    rows = format_match(MatchStats.from_results("scripted", "scripted", results)).splitlines()
    assert rows[2].startswith("scripted (A)") and rows[3].startswith("scripted (B)")
    rows = format_match(MatchStats.from_results("scripted", "frozen", results)).splitlines()
    assert rows[2].split()[0] == "scripted" and rows[3].split()[:3] == ["frozen", "1",
                                                                          "(50.0%)"]


def test_cli_round_robin_prints_the_stored_episode_ids(tmp_path, capsys):
    path = tmp_path / "t.sqlite"
    with EpisodeDB(path) as db:  # ids of a new tournament do not start at 1
        db.add_episodes(db.create_tournament("match", ["a", "b"], 0, 2, {}),
                        [_result(0, "blue", "time_limit", "time_limit", 5)])
    argv = ["tournament", "--round-robin", "frozen", "scripted", "straight", "--episodes", "2",
            "--workers", "2", "--max-steps", "5", "--db", str(path), "--no-progress"]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    with sqlite3.connect(path) as conn:
        low, high, status = conn.execute(
            "SELECT MIN(e.id), MAX(e.id), t.status FROM episodes e JOIN tournaments t "
            "ON t.id = e.tournament_id WHERE t.id = 2").fetchone()
    assert (low, high, status) == (2, 7, "finished")
    assert "as tournament 2, episode ids 2-7;" in text



FLAKY = '''
import numpy as np
FAIL_AT = {"episode": None}
class Flaky:
    """Stands still; raises in the episode counted FAIL_AT["episode"] (from 0)."""
    def __init__(self):
        self.episodes = -1
    def reset(self):
        self.episodes += 1
        if FAIL_AT["episode"] is not None and self.episodes >= FAIL_AT["episode"]:
            raise RuntimeError("the machine went away")
    def act(self, observation):
        return np.zeros(3)
def make():
    return Flaky()
'''


def test_an_interrupted_tournament_resumes_to_the_whole_tournament(tmp_path, monkeypatch,
                                                                    capsys):
    import importlib
    import sys

    (tmp_path / "flaky_policy.py").write_text(FLAKY)
    monkeypatch.syspath_prepend(str(tmp_path))
    flaky = importlib.import_module("flaky_policy")
    config = TournamentConfig(episodes=6, seed=2, workers=1, env=SHORT, progress=False,
                              batch=2)
    db = tmp_path / "t.sqlite"
    flaky.FAIL_AT["episode"] = 2  # one object a side: the third of its side, episode 4
    with pytest.raises(RuntimeError, match="went away"):
        run(["scripted", "flaky_policy:make"], config, db=db)
    with EpisodeDB(db) as opened:
        (row,) = opened.tournaments()
        assert row["status"] == "interrupted" and len(opened.episodes(row["id"])) == 4
    flaky.FAIL_AT["episode"] = None
    sys.modules.pop("flaky_policy")  # a fresh process would load it afresh
    assert cli.main(["tournament", "--resume", "--db", str(db), "--workers", "1",
                     "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "match: 6 episodes" in printed and f"tournament {row['id']}" in printed
    whole = run(["scripted", "flaky_policy:make"], config, db=tmp_path / "whole.sqlite")
    with EpisodeDB(db) as opened:
        assert opened.tournament(row["id"])["status"] == "finished"
        resumed = opened.episodes(row["id"])
    key = [(r.spec, r.blue_outcome, r.red_outcome, r.steps, r.blue_return) for r in resumed]
    assert key == [(r.spec, r.blue_outcome, r.red_outcome, r.steps, r.blue_return)
                   for r in whole.results]
    # nothing left to resume; and a resume takes the stored set-up only
    assert cli.main(["tournament", "--resume", "--db", str(db)]) == 2
    assert "no interrupted tournament" in capsys.readouterr().err
    assert cli.main(["tournament", "--resume", str(row["id"]), "--db", str(db)]) == 2
    assert "is finished: nothing to resume" in capsys.readouterr().err
    assert cli.main(["tournament", "--resume", "--episodes", "4", "--db", str(db)]) == 2
    assert "drop --episodes" in capsys.readouterr().err


def test_game_stats_count_goals_and_the_goal_difference():
    results = [_result(0, "blue", "goal", "conceded", 100),     # A scores as blue
               _result(1, "red", "conceded", "goal", 300),      # A scores as red
               _result(2, "blue", "conceded", "goal", 200),     # B scores as red
               _result(3, "red", "time_limit", "time_limit", 600)]
    s = MatchStats.from_results("A", "B", results, task="game")
    assert (s.a.dribbles, s.b.dribbles, s.time_outs) == (2, 1, 1)
    assert [r.end for r in results] == ["goal", "goal", "goal", "time_limit"]
    assert s.goal_difference == pytest.approx(1 / 4)
    # the differences 1, 1, -1, 0: mean 1/4, sample sd sqrt(11/12), half-width 1.96 sd / 2,
    # the upper bound clipped to the largest difference, 1
    half = 1.959963984540054 * math.sqrt(11 / 12) / 2
    assert s.goal_difference_ci == pytest.approx((0.25 - half, 1.0))
    d = s.to_dict()
    assert (d["goals_for"], d["goals_against"], d["task"]) == (2, 1, "game")
    assert d["goal_difference_ci_low"] == pytest.approx(0.25 - half)
    table = format_match(s)
    assert "goals (per episode)" in table and "goal difference per episode" in table
    assert "goals_for" not in MatchStats.from_results("A", "B", results).to_dict()


def test_a_game_tournament_plays_and_replays(tmp_path, capsys):
    db, out = tmp_path / "g.sqlite", tmp_path / "g.json"
    argv = ["tournament", "scripted-player", "frozen", "--task", "game", "--episodes", "2",
            "--workers", "1", "--seed", "1", "--db", str(db), "--json", str(out),
            "--no-progress"]
    assert cli.main(argv) == 0
    assert "goal difference per episode" in capsys.readouterr().out
    pair = json.loads(out.read_text())["pairs"][0]
    # the scripted player scores on a goal kept by no one, from both ends
    assert (pair["goals_for"], pair["goals_against"], pair["goal_difference"]) == (2, 0, 1.0)
    with EpisodeDB(db) as opened:
        (t,) = opened.tournaments()
        assert t["config"]["env"] == {"task": "game"}
        assert {r.end for r in opened.episodes(t["id"])} == {"goal"}
        first = opened.episode_ids(t["id"])[0]
    assert replay(db, first).matches


@pytest.mark.parametrize(("argv", "message"), [
    (["tournament", "scripted", "frozen", "--task", "game"], "plays dribble, not game"),
    (["tournament", "scripted-player", "frozen"], "plays game, not dribble"),
    (["tournament", "scripted-player", "frozen", "--task", "rugby"], "invalid choice"),
])
def test_a_tournament_refuses_a_policy_of_another_task(tmp_path, capsys, argv, message):
    assert cli.main([*argv, "--no-db", "--no-progress"]) == 2
    assert message in capsys.readouterr().err


def test_the_runner_refuses_an_unknown_task():
    from league.episodes import EpisodeRunner

    with pytest.raises(ValueError, match="dribble or game, got 'racing'"):
        EpisodeRunner({"task": "racing"})
