"""``soccer-marl eval suite``: a dribbler against the suite's opponents, per episode, with the
reference's figures beside it; on a handful of short episodes."""

from __future__ import annotations

import json

import pytest

from league.episodes import EpisodeResult, EpisodeSpec
from league.stats import MatchStats
from league.suite import SUITE, SuiteConfig, format_suite, run_suite
from soccer_marl.cli import main

SHORT = SuiteConfig(episodes=2, workers=1, env={"max_steps": 25}, progress=False)


def test_the_suite_names_every_hand_coded_opponent_and_random():
    assert set(SUITE) == {"frozen", "scripted", "blocker", "random", "pursuer", "guard"}


def test_a_short_suite_gives_each_opponents_row_and_the_worst():
    result = run_suite("random", SHORT, ["frozen", "blocker"])
    assert result.opponents == ["frozen", "blocker"]
    for opponent in ("frozen", "blocker"):
        match, reference = result.matches[opponent], result.references[opponent]
        assert match.episodes == reference.episodes == 2
        assert (match.a.policy, match.b.policy) == ("random", opponent)
        assert reference.a.policy == "scripted"
        ends = match.time_outs + match.falls + match.outs + match.ball_outs + match.decisive
        assert ends == 2  # every episode ended one way
    worst, rate = result.worst
    assert rate == min(result.matches[o].a.dribble_rate for o in result.opponents)
    assert result.matches[worst].a.dribble_rate == rate
    data = json.loads(json.dumps(result.to_dict()))
    row = data["opponents"]["blocker"]
    assert row["policy"]["player"]["policy"] == "random"
    assert row["reference"]["player"]["policy"] == "scripted"
    for key in ("dribble_rate", "dribble_rate_ci_low", "fall_rate", "out_rate", "fall_causes"):
        assert key in row["policy"]["player"]
    for key in ("m", "time_out_rate", "ball_out_rate"):
        assert key in row["policy"]
    text = format_suite(result)
    assert "random dribbles" in text and "scripted dribbles" in text and "worst" in text


def test_the_reference_is_left_out_against_itself_and_on_request():
    result = run_suite("blocker", SHORT, ["scripted"])
    assert result.references == {}  # the scripted dribbler against itself: no reference row
    alone = run_suite("blocker", SHORT, ["frozen"], reference=None)
    assert alone.references == {} and alone.to_dict()["opponents"]["frozen"]["reference"] is None


def test_bad_suites_fail_before_any_episode():
    with pytest.raises(ValueError, match="named twice"):
        run_suite("scripted", SHORT, ["frozen", "frozen"])
    with pytest.raises(ValueError, match="at least one"):
        run_suite("scripted", SHORT, [])
    with pytest.raises(ValueError, match="did you mean"):
        run_suite("scripted", SHORT, ["blokcer"])


def test_fall_causes_are_counted_per_side():
    spec = EpisodeSpec(0, 1, "A", "B", "blue")
    results = [EpisodeResult(spec, "fell", "opponent_fell", 10, 1.0, 0.0, 0.0, "opponent"),
               EpisodeResult(EpisodeSpec(1, 1, "A", "B", "red"), "opponent_fell", "fell", 10,
                             1.0, 0.0, 0.0, None, "request"),
               EpisodeResult(spec, "fell", "opponent_fell", 10, 1.0, 0.0, 0.0)]  # from a db
    stats = MatchStats.from_results("A", "B", results)
    assert stats.a.fall_causes == {"opponent": 1, "ball": 0, "request": 1, "other": 0,
                                   "unrecorded": 1}
    assert sum(stats.b.fall_causes.values()) == 0


def test_the_command_prints_and_writes_the_suite(tmp_path, capsys):
    out = tmp_path / "suite.json"
    assert main(["eval", "suite", "scripted", "--opponents", "frozen", "--episodes", "2",
                 "--max-steps", "20", "--quiet", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "worst dribble rate" in printed
    data = json.loads(out.read_text())
    assert data["command"].startswith("soccer-marl eval suite")
    assert data["opponents"]["frozen"]["policy"]["episodes"] == 2
    assert data["worst_opponent"] == "frozen"
