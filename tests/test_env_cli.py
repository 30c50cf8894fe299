"""``soccer-marl bench env`` and ``soccer-marl video``."""

from __future__ import annotations

import json

import pytest

from soccer_marl import cli


def test_bench_env_writes_json(tmp_path, capsys):
    out = tmp_path / "env.json"
    argv = ["bench", "env", "--steps", "30", "--workers", "1", "--physics-cycles", "200",
            "--repeats", "1", "--paired-rounds", "2", "--json", str(out)]
    assert cli.main(argv) == 0
    result = json.loads(out.read_text())
    for task in ("racing", "dribble"):
        r = result["tasks"][task]
        one = r["one_process"]
        assert one["steps_per_second"] > 0 and one["cpu_us_per_cycle"] > 0
        assert one["cycles_per_second"] == pytest.approx(5 * one["steps_per_second"])
        assert r["per_core_steps_per_second"] > 0
        bound = r["bound"]
        # MuJoCo alone replayed the environment's own run, ending in its exact final state
        assert bound["replay_exact"] and bound["cycles"] == 200
        assert bound["us_per_cycle"] == pytest.approx(
            bound["us_per_physics_step"] * bound["substeps_per_cycle"])
        assert r["bound_steps_per_second"] == pytest.approx(bound["cycles_per_second"] / 5)
        assert r["ratio_to_bound"] == pytest.approx(
            one["cycles_per_second"] / bound["cycles_per_second"])
        paired = r["paired_ratio_to_bound"]  # bound, environment, bound: twice
        assert paired["rounds"] == 2 and len(paired["ratios"]) == 2
        assert paired["min"] <= paired["median"] <= paired["max"] and paired["min"] > 0
        assert r["x_simspark"] == pytest.approx(
            one["cycles_per_second"] / result["simspark"]["single_threaded"][task])
    assert result["simspark"]["single_threaded"] == {"dribble": 951.0, "racing": 1826.0}
    assert set(result["aims"]) == {"racing_cycles_per_second", "dribble_cycles_per_second",
                                   "dribble_share_of_bound", "all_processes_over_one"}
    assert result["aims"]["dribble_cycles_per_second"]["aim"] == pytest.approx(4755.0)
    assert result["command"] == "soccer-marl " + " ".join(argv)
    printed = capsys.readouterr().out
    assert "of the bound" in printed and "SimSpark 0.3.2" in printed
    assert "paired with its bound (2 rounds" in printed


def test_video_gif(tmp_path, capsys):
    out = tmp_path / "episode.gif"
    argv = ["video", "scripted", "--task", "dribble", "--opponent", "frozen",
            "--out", str(out), "--seconds", "0.4", "--fps", "10", "--width", "160",
            "--height", "120"]
    assert cli.main(argv) == 0
    from PIL import Image

    with Image.open(out) as gif:
        assert gif.size == (160, 120)
        assert gif.n_frames == 5  # the reset's frame and one per 0.1 s
    assert "5 frames" in capsys.readouterr().out


def test_video_mp4(tmp_path):
    out = tmp_path / "race.mp4"
    assert cli.main(["video", "--task", "racing", "--out", str(out), "--seconds", "0.5",
                     "--width", "160", "--height", "128"]) == 0
    assert out.stat().st_size > 1000


def test_video_of_a_game_shows_the_goals(tmp_path):
    import numpy as np
    from PIL import Image

    out = tmp_path / "game.gif"
    assert cli.main(["video", "--task", "game", "--out", str(out), "--seconds", "0.2",
                     "--fps", "10", "--width", "320", "--height", "240"]) == 0
    with Image.open(out) as gif:
        frame = np.asarray(gif.convert("RGB"), dtype=float)
    # the nets and posts are pale grey-white, off the green grass on either side of the view
    pale = (frame.min(axis=2) > 150).mean(axis=0)
    assert pale[:40].max() > 0.05 and pale[-40:].max() > 0.05


def test_video_rejects_bad_output(tmp_path, capsys):
    assert cli.main(["video", "--out", str(tmp_path / "x.avi"), "--seconds", "0.1"]) == 2
    assert ".mp4 or .gif" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_video_library_checks_before_simulating(tmp_path):
    from soccer_marl.video import record

    with pytest.raises(ValueError, match="fps must be a positive"):
        record("dribble", "scripted", "frozen", tmp_path / "x.gif", 1.0, fps=0)
    with pytest.raises(ValueError, match="unknown policy 'nosuch'"):
        record("dribble", "nosuch", "frozen", tmp_path / "x.gif", 1.0)
    assert not list(tmp_path.iterdir())
