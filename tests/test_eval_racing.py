"""``soccer-marl eval racing``: the metrics on hand-built trajectories, and the command's JSON
and PNG on short runs."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest
import torch

from soccer_marl.cli import main
from soccer_marl.evaluation.racing import (
    FINISH_X_M,
    RaceRun,
    compare,
    finish_crossing,
    output_name,
    summarize,
)

DT = 0.1  # s per policy step: 10 Hz, the racing default


def run(xs, ys, outcome: str, seed: int = 0) -> RaceRun:
    return RaceRun(seed, outcome, np.asarray(xs, float), np.asarray(ys, float), DT)


def test_finish_crossing_interpolates_between_steps():
    # 9 m in the step before, 18.5 m after: the line is crossed 9 / 9.5 of the way through
    t, y = finish_crossing([0.0, 9.0, 18.5], [0.0, 0.5, 1.45], DT)
    f = 9.0 / 9.5
    assert t == pytest.approx((1 + f) * DT)
    assert y == pytest.approx(0.5 + f * 0.95)
    assert finish_crossing([0.0, 5.0, 17.9], [0, 0, 0], DT) is None
    assert finish_crossing([18.0], [0.3], DT) == (0.0, 0.3)


def test_run_speed_and_offset():
    straight = run(np.linspace(0.0, 18.0, 181), np.zeros(181), "finished")  # 0.1 m per step
    assert straight.speed == pytest.approx(1.0)  # 18 m in 18 s
    assert straight.lateral_offset == pytest.approx(0.0)
    drifting = run([0.1, 6.1, 12.1, 18.1], [0.0, -0.4, -0.8, -1.2], "finished")
    t = 2 * DT + (18.0 - 12.1) / 6.0 * DT
    assert drifting.speed == pytest.approx((FINISH_X_M - 0.1) / t)
    assert drifting.lateral_offset == pytest.approx(0.8 + (5.9 / 6.0) * 0.4)
    fallen = run([0.0, 3.0], [0.0, 0.1], "fell")
    assert fallen.speed is None and fallen.lateral_offset is None
    record = drifting.record()
    assert record["outcome"] == "finished" and record["final_y_m"] == pytest.approx(-1.2)


def test_summarize_counts_and_means():
    runs = [run(np.linspace(0, 18, 181), np.zeros(181), "finished", 0),        # 1.0 m/s, 0 m
            run(np.linspace(0, 18, 361), np.full(361, 1.0), "finished", 1),    # 0.5 m/s, 1 m
            run([0.0, 4.0], [0.0, 0.1], "fell", 2),
            run([0.0, 9.0], [0.0, 2.1], "left_track", 3),
            run([0.0, 9.0], [0.0, -2.1], "left_track", 4),
            run([0.0, 1.0], [0.0, 0.0], "time_limit", 5)]
    s = summarize(runs)
    assert (s["runs"], s["finished"], s["falls"], s["left_track"], s["time_limit"]) == \
        (6, 2, 1, 2, 1)
    assert s["finish_rate"] == pytest.approx(2 / 6)
    assert s["mean_speed_m_s"] == pytest.approx(0.75)
    assert s["mean_lateral_offset_m"] == pytest.approx(0.5)
    assert s["max_lateral_offset_m"] == pytest.approx(1.0)
    empty = summarize([run([0.0], [0.0], "fell")])
    assert empty["mean_speed_m_s"] is None and empty["finish_rate"] == 0.0


def test_output_names():
    assert output_name("go-straight") == "racing_go_straight"
    assert output_name("runs/racing/model_300.pt") == "racing_model_300"


def png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_the_baseline_against_itself_is_raced_once(tmp_path, capsys):
    code = main(["eval", "racing", "go-straight", "--runs", "1", "--max-steps", "15",
                 "--out", str(tmp_path), "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "1 run each on seed 0," in printed
    assert "go-straight (the baseline, GoStraight 0.5 m/s)" in printed
    assert "(baseline)" not in printed  # no second column of the same runs
    data = json.loads((tmp_path / "racing_go_straight.json").read_text())
    assert data["policy"]["runs"] == data["baseline"]["runs"]


def test_eval_racing_command_writes_the_figures(tmp_path, capsys):
    code = main(["eval", "racing", "go-straight=0.6", "--runs", "2", "--max-steps", "25",
                 "--seed", "4", "--out", str(tmp_path), "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "mean speed" in printed and "GoStraight 0.5 m/s (baseline)" in printed
    width, height = png_size(tmp_path / "racing_go_straight_0_6.png")
    assert 800 <= width <= 3000 and 200 <= height <= 1500 and width > 2 * height
    data = json.loads((tmp_path / "racing_go_straight_0_6.json").read_text())
    assert data["runs"] == 2 and data["seeds"] == [4, 5] and data["deterministic"]
    assert data["env"]["max_steps"] == 25
    for side in ("policy", "baseline"):
        summary = data[side]["summary"]
        for key in ("finish_rate", "mean_speed_m_s", "mean_lateral_offset_m", "falls",
                    "left_track", "time_limit"):
            assert key in summary, key
        assert [r["seed"] for r in data[side]["runs"]] == [4, 5]
        assert summary["time_limit"] == 2  # 2.5 s cannot cover 18 m
    # the faster policy gets further than the baseline on the same seeds
    assert all(p["final_x_m"] > b["final_x_m"] for p, b in
               zip(data["policy"]["runs"], data["baseline"]["runs"], strict=True))


class Forward(torch.nn.Module):
    """A tiny racing network: 0.9 m/s straight on, whatever it sees (normalised: 1 = limit)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.zeros(x.shape[0], 3) + torch.tensor([1.0, 0.0, 0.0]) + 0.0 * x[:, :3]


def test_eval_racing_with_a_policy_file(tmp_path):
    path = tmp_path / "fast.pt"
    torch.jit.script(Forward()).save(str(path))
    result = compare(str(path), runs=1, max_steps=15, show_progress=False)
    assert result.policy_info["format"] == "torchscript" and result.policy_info["normalized"]
    (fast,), (base,) = result.policy_runs, result.baseline_runs
    assert fast.xs[-1] > base.xs[-1]  # 0.9 m/s requested against 0.5
    plot = result.plot(tmp_path / "fig.png")
    assert png_size(plot)[0] > 800


def test_eval_racing_errors(tmp_path, capsys):
    assert main(["eval", "racing", str(tmp_path / "missing.pt"), "--runs", "1",
                 "--out", str(tmp_path)]) == 2
    assert "missing.pt" in capsys.readouterr().err
    (tmp_path / "bad.onnx").write_text("not a network")
    assert main(["eval", "racing", str(tmp_path / "bad.onnx"), "--runs", "1",
                 "--out", str(tmp_path)]) == 2
    assert "not a policy file" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.png"))
