"""``soccer-marl eval dribble``: the paper's protocol, its figures on hand-made episodes, and the
command's JSON on short runs."""

from __future__ import annotations

import json

import pytest

from soccer_marl.cli import main
from soccer_marl.evaluation.dribble import DribbleEpisode, evaluate, format_summary, summarize


def test_summarize_counts_decisive_episodes_only():
    episodes = [DribbleEpisode(0, "dribbled", 200), DribbleEpisode(1, "dribbled", 300),
                DribbleEpisode(2, "opponent_dribbled", 100), DribbleEpisode(3, "fell", 50),
                DribbleEpisode(4, "time_limit", 3000)]
    s = summarize(episodes)
    assert (s["dribbles"], s["opponent_dribbles"], s["decisive"]) == (2, 1, 3)
    assert s["m"] == pytest.approx(2 / 3) and s["ci_low"] < 2 / 3 < s["ci_high"]
    assert s["decisive_rate"] == pytest.approx(0.6) and s["time_out_rate"] == pytest.approx(0.2)
    assert s["mean_dribble_steps"] == 250 and s["mean_opponent_dribble_steps"] == 100
    assert s["outcomes"] == {"dribbled": 2, "fell": 1, "opponent_dribbled": 1,
                             "time_limit": 1}
    empty = summarize([DribbleEpisode(0, "ball_out", 10)])
    assert empty["m"] is None and empty["ci_low"] is None


def test_summarize_gives_the_per_episode_figures():
    episodes = [DribbleEpisode(0, "dribbled", 200), DribbleEpisode(1, "dribbled", 300),
                DribbleEpisode(2, "opponent_dribbled", 100), DribbleEpisode(3, "fell", 50),
                DribbleEpisode(4, "time_limit", 3000), DribbleEpisode(5, "out", 40),
                DribbleEpisode(6, "ball_out", 30), DribbleEpisode(7, "fell", 20)]
    s = summarize(episodes)
    # shares of all 8 episodes; Wilson's bounds for 2 of 8 and 1 of 8 worked out by hand (the
    # roots p of (p - k/n)^2 = z^2 p (1 - p) / n, z = 1.959964)
    assert s["dribble_rate"] == 2 / 8 and s["opponent_dribble_rate"] == 1 / 8
    assert (s["dribble_rate_ci_low"], s["dribble_rate_ci_high"]) == pytest.approx(
        (0.071479, 0.590725), abs=1e-6)
    assert (s["opponent_dribble_rate_ci_low"], s["opponent_dribble_rate_ci_high"]) == \
        pytest.approx((0.022417, 0.470888), abs=1e-6)
    assert (s["time_out_rate"], s["fall_rate"], s["out_rate"], s["ball_out_rate"]) == (
        1 / 8, 2 / 8, 1 / 8, 1 / 8)
    assert s["decisive_rate"] == 3 / 8 and s["m"] == pytest.approx(2 / 3)  # the paper's M stays
    json.dumps(s)  # plain data
    text = format_summary("ppo-dribble", "scripted", s)
    assert "policy 2 (25.0% of all episodes) [7.1%, 59.1%]" in text
    assert "scripted 1 (12.5% of all episodes) [2.2%, 47.1%]" in text
    assert ("time-outs 12.5%, policy fell 25.0%, policy out of the area 12.5%, ball out 12.5%"
            in text)
    assert "paper's M (decisive only) 66.7% [" in text and "over 3 decisive episodes" in text
    assert max(len(line) for line in text.splitlines()) <= 100
    empty = summarize([DribbleEpisode(0, "ball_out", 10)])
    assert empty["dribble_rate"] == 0.0 and empty["ball_out_rate"] == 1.0
    assert "paper's M (decisive only) - over 0" in format_summary("p", "o", empty)


def test_the_same_seeds_give_the_same_episodes_in_one_process_or_two():
    one = evaluate("scripted", "frozen", episodes=2, seed=3, workers=1,
                   env_config={"max_steps": 40}, progress=False)
    two = evaluate("scripted", "frozen", episodes=2, seed=3, workers=2,
                   env_config={"max_steps": 40}, progress=False)
    assert one == two and [e.seed for e in one] == [3, 4]
    assert all(e.steps <= 40 for e in one)


def test_eval_dribble_command_writes_the_figures(tmp_path, capsys):
    out = tmp_path / "e.json"
    assert main(["eval", "dribble", "scripted", "--opponent", "frozen", "--episodes", "2",
                 "--max-steps", "30", "--json", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "the paper's protocol" in text and "paper's M (decisive only)" in text
    data = json.loads(out.read_text())
    assert data["summary"]["episodes"] == 2 and len(data["episodes"]) == 2
    assert {"dribble_rate", "dribble_rate_ci_low", "dribble_rate_ci_high",
            "opponent_dribble_rate", "time_out_rate", "fall_rate", "out_rate", "ball_out_rate",
            "m", "ci_low", "ci_high"} <= set(data["summary"])
    assert data["env"] == {"max_steps": 30} and data["opponent"] == "frozen"


def test_eval_dribble_errors(tmp_path, capsys):
    assert main(["eval", "dribble", "scriptd", "--episodes", "1",
                 "--out", str(tmp_path)]) == 2
    assert "did you mean 'scripted'?" in capsys.readouterr().err
    assert main(["eval", "dribble", "scripted", "--opponent", str(tmp_path / "no.pt"),
                 "--episodes", "1", "--out", str(tmp_path)]) == 2
    assert "no.pt" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.json"))
