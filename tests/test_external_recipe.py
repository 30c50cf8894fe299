"""The recipe for users' own learners (issue 33): Stable-Baselines3's PPO through SuperSuit on
the PettingZoo dribble with its curriculum, as ``benchmarks/external.py`` runs it and as
``docs/environment.md`` shows it, each on a tiny budget: it trains, saves a model that
``policies.make_policy`` loads as the trained policy (its normaliser included), and plays a
tournament against Frozen; bad settings fail at once."""

from __future__ import annotations

import json
import re
import runpy
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="stable-baselines3 is an optional client: "
                                                "pip install -e '.[clients]'")
pytest.importorskip("supersuit", reason="supersuit is an optional client")

REPO = Path(__file__).resolve().parent.parent
DOCS = REPO / "docs" / "environment.md"
#: The docs' block is the one after the not-run marker that names this file.
MARKER = re.compile(r"<!--\s*not-run:.*test_external_recipe\.py.*-->")
#: How the docs' block is cut down to a tiny budget: each text must be in the block.
TINY = {"STEPS, COPIES, EPISODES = 1_600_000, 16, 200": "STEPS, COPIES, EPISODES = 256, 2, 2",
        "max_steps=600": "max_steps=20",
        "TournamentConfig(episodes=EPISODES, workers=2)":
            "TournamentConfig(episodes=EPISODES, workers=2, env={'max_steps': 30})"}


@pytest.fixture
def external(benchmark_script):
    return benchmark_script("external")


def docs_block() -> str:
    """The recipe's Python block in docs/environment.md."""
    lines = DOCS.read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if MARKER.search(line))
    fence = next(i for i in range(start + 1, len(lines)) if lines[i].strip())
    assert lines[fence].strip() == "```python", "the marker must stand right before the block"
    end = next(i for i in range(fence + 1, len(lines)) if lines[i].strip() == "```")
    return "\n".join(lines[fence + 1:end]) + "\n"


def _normalised(obs: np.ndarray, spec: dict) -> np.ndarray:
    mean, var = np.asarray(spec["mean"]), np.asarray(spec["var"])
    return np.clip((obs - mean) / np.sqrt(var + spec["epsilon"]), -spec["clip"], spec["clip"])


@pytest.mark.filterwarnings("ignore:The .render_mode. attribute is not defined")  # SuperSuit
def test_recipe_trains_saves_a_loadable_model_and_plays_frozen(external, tmp_path):
    from stable_baselines3 import PPO

    from policies import make_policy

    lines: list[str] = []
    out = tmp_path / "model.zip"
    result = external.run_recipe(out=out, steps=256, minutes=2, copies=2, workers=0,
                                 max_steps=20, n_steps=32, episodes=2, eval_workers=1,
                                 eval_env={"max_steps": 30}, progress_seconds=0,
                                 log=lines.append)
    training, frozen = result["training"], result["frozen"]
    assert training["steps"] >= 256 and not training["stopped_by_clock"]
    assert training["steps_per_second"] > 0 and training["wall_seconds"] > 0
    assert training["curriculum"]["opponent_stages"] == ["frozen", "mixture"]
    assert training["curriculum"]["opponent_steps"] == [64]  # half of each copy's 128 steps
    progress = [line for line in lines if "episodes: return" in line]
    assert progress and "frozen c=0.3" in progress[0] and "mixture c=1" in progress[-1]
    # the figures, from a real tournament against Frozen
    assert frozen["episodes"] == 2 and frozen["b"]["policy"] == "frozen"
    for key in ("dribble_rate", "out_rate", "fall_rate", "wall_seconds", "steps_per_second"):
        assert 0 <= frozen[key] <= (1 if key.endswith("rate") else float("inf")), key
    assert len(frozen["dribble_rate_ci"]) == 2 and "m" in frozen
    assert 0 < frozen["env_steps"] <= 2 * 30
    assert set(result["aims"]) == {"dribble_rate", "out_rate", "total_minutes"}
    # the model make_policy loads is the trained policy, VecNormalize's statistics included
    policy = make_policy(str(out), task="dribble")
    assert policy.normalized and policy.deterministic
    with zipfile.ZipFile(out) as archive:
        spec = json.loads(archive.read("soccer_marl.json"))["observation_normalizer"]
    model = PPO.load(out, device="cpu")
    obs = np.random.default_rng(0).normal(0.0, 1.0, (5, 17)).astype(np.float32)
    expected, _ = model.predict(_normalised(obs, spec).astype(np.float32), deterministic=True)
    acted = np.stack([policy.act(o) for o in obs])
    np.testing.assert_allclose(acted, np.clip(expected, -1, 1), atol=1e-5)


@pytest.mark.filterwarnings("ignore:The .render_mode. attribute is not defined")  # SuperSuit
def test_the_copies_walk_and_are_seeded_apart(external):
    """Every copy is built afresh (a pickled environment's robots would stand still) and
    seeded ``seed + index``: the same seed gives the same spawns, the copies differ."""
    starts = []
    for _ in range(2):
        venv = external.make_venv(steps=1000, copies=2, workers=0, max_steps=50, seed=7)
        venv.reset()
        starts.append(venv.get_original_obs().copy())
        for _ in range(15):
            venv.step(np.tile(np.array([0.6, 0.0, 0.0], np.float32), (2, 1)))
        speed = np.hypot(*venv.get_original_obs()[:, 4:6].T)  # vx, vy
        venv.close()
        assert (speed > 0.05).all(), speed
    np.testing.assert_array_equal(starts[0], starts[1])
    assert not np.array_equal(starts[0][0], starts[0][1])


def test_bad_settings_fail_before_anything_runs(external, tmp_path, capsys):
    out = tmp_path / "model.zip"
    with pytest.raises(ValueError, match="steps must be a positive integer, got -5"):
        external.train(out=out, steps=-5)
    with pytest.raises(ValueError, match="minutes must be a positive number"):
        external.run_recipe(out=out, minutes=0)
    with pytest.raises(ValueError, match="episodes must be even"):
        external.run_recipe(out=out, episodes=3)
    with pytest.raises(ValueError, match="must end in .zip"):
        external.train(out=tmp_path / "model.pt", steps=10)
    with pytest.raises(SystemExit):
        external.main(["--copies", "0", "--json", str(tmp_path / "r.json")])
    assert "copies must be a positive integer" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_docs_recipe_matches_the_benchmark(external, tmp_path):
    block = docs_block()
    namespace = runpy.run_path(str(_write(block, tmp_path / "recipe.py")), run_name="not_main")
    assert (namespace["STEPS"], namespace["COPIES"]) == (external.STEPS, external.COPIES)
    assert namespace["EPISODES"] == external.EPISODES
    assert namespace["curriculum"].to_dict() == external.curriculum(external.STEPS,
                                                                    external.COPIES).to_dict()
    for text in (f"max_steps={external.MAX_STEPS}", "n_steps=2048 // COPIES",
                 "batch_size=512", "n_epochs=5", "ent_coef=0.005", "max_grad_norm=1.0",
                 "math.log(0.5)", "norm_obs=True, norm_reward=True",
                 "MakeCPUAsyncConstructor(2)", "env.reset(seed=index)"):
        assert text in block, text
    assert external.N_STEPS * external.COPIES == 2048
    assert external.N_STEPS * external.COPIES // external.MINIBATCHES == 512


def _write(text: str, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def test_docs_recipe_runs_on_a_tiny_budget(tmp_path):
    from policies import make_policy

    block = docs_block()
    for old, new in TINY.items():
        assert block.count(old) == 1, f"the docs' recipe no longer has {old!r}"
        block = block.replace(old, new)
    script = _write(block, tmp_path / "recipe.py")
    done = subprocess.run([sys.executable, script.name], cwd=tmp_path, capture_output=True,
                          text=True, timeout=150)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    assert "dribbled past Frozen in" in done.stdout
    policy = make_policy(str(tmp_path / "dribbler.zip"), task="dribble")
    assert policy.normalized and np.isfinite(policy.act(np.zeros(17, np.float32))).all()
