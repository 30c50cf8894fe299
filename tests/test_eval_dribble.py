"""``soccer-marl eval dribble``: the paper's protocol, its figures on hand-made episodes, and the
command's JSON on short runs."""

from __future__ import annotations

import json

import pytest

from soccer_marl.cli import main
from soccer_marl.evaluation.dribble import DribbleEpisode, evaluate, summarize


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
                 "--max-steps", "30", "--json", str(out), "--quiet"]) == 0
    assert "the paper's protocol" in capsys.readouterr().out
    data = json.loads(out.read_text())
    assert data["summary"]["episodes"] == 2 and len(data["episodes"]) == 2
    assert data["env"] == {"max_steps": 30} and data["opponent"] == "frozen"


def test_eval_dribble_errors(tmp_path, capsys):
    assert main(["eval", "dribble", "scriptd", "--episodes", "1",
                 "--out-dir", str(tmp_path)]) == 2
    assert "did you mean 'scripted'?" in capsys.readouterr().err
    assert main(["eval", "dribble", "scripted", "--opponent", str(tmp_path / "no.pt"),
                 "--episodes", "1", "--out-dir", str(tmp_path)]) == 2
    assert "no.pt" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.json"))
