"""benchmarks/collection.py: where a training run's time goes, and the workload measurement."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def collection(benchmark_script):
    return benchmark_script("collection")


def _row(steps, iteration, env, update):
    return {"steps": steps, "iteration_seconds": iteration, "env_seconds": env,
            "update_seconds": update}


def test_the_breakdown_leaves_the_first_iteration_out(collection):
    rows = [_row(100, 9.0, 8.0, 0.5),  # the first: the workers' start-up, not counted
            _row(200, 1.0, 0.6, 0.3), _row(300, 1.0, 0.8, 0.1)]
    parts = collection.breakdown(rows)
    assert parts["env"] == pytest.approx(0.7) and parts["update"] == pytest.approx(0.2)
    assert parts["other"] == pytest.approx(0.1)
    assert parts["env_steps_per_second"] == pytest.approx(200 / 1.4)
    # a learner that does not report its update: all of it counts as the rest
    parts = collection.breakdown([_row(100, 1.0, 0.5, None), _row(200, 1.0, 0.5, None)])
    assert parts["update"] == 0.0 and parts["other"] == pytest.approx(0.5)
    with pytest.raises(ValueError, match="at least two progress rows"):
        collection.breakdown(rows[:1])


def test_the_workload_measures_a_rollout_and_bench_env_interleaved(collection):
    from soccer_marl.adapters.numpy_actor import GaussianActor
    from soccer_marl.envs.single_agent import SingleAgentEnv

    size = SingleAgentEnv(task="racing").observation_space.shape[0]
    rng = np.random.default_rng(0)
    weights = [(0.1 * rng.normal(size=(size, 16))).astype(np.float32),
               (0.1 * rng.normal(size=(16, 3))).astype(np.float32)]
    actor = GaussianActor(np.zeros(size, np.float32), np.ones(size, np.float32),
                          tuple((w, np.zeros(w.shape[1], np.float32)) for w in weights),
                          ("Tanh",), np.full(3, 0.3, np.float32))
    result = collection.measure_workload("racing", 2, actor, steps=64, repeats=2)
    assert set(result) == {"rollout", "bench_env"}
    assert all(len(v) == 2 and min(v) > 0 for v in result.values())


def test_the_ceiling_pays_the_update_on_one_core_of_the_workers(collection):
    parts = {"env": 0.8, "update": 0.2, "other": 0.0}
    # 0.2 core-seconds of update against 2 x 0.8 of rollouts: 1/9 of the CPU time goes to it
    assert collection.ceiling(0.9, parts, 2) == pytest.approx(0.9 * 8 / 9)
    assert collection.ceiling(1.0, {"env": 1.0, "update": 0.0, "other": 0.0}, 2) == 1.0
    assert collection.ceiling(1.0, parts, 1) < collection.ceiling(1.0, parts, 2)


def test_a_run_of_one_task_keeps_the_other_tasks_record(collection, tmp_path):
    import json

    path = tmp_path / "collection.json"
    assert collection.kept_tasks(path, ["dribble"]) == {}  # no record yet
    path.write_text(json.dumps({"command": "old", "machine": {"date": "d0"},
                                "tasks": {"racing": {"ratio_judged": 0.8},
                                          "dribble": {"ratio_judged": 0.7}}}))
    # the measured task's old figures go, the other's stay with the file's provenance
    assert collection.kept_tasks(path, ["dribble"]) == {
        "racing": {"ratio_judged": 0.8, "command": "old", "machine": {"date": "d0"}}}
    assert collection.kept_tasks(path, ["racing", "dribble"]) == {}
    path.write_text("[1, 2]")
    with pytest.raises(SystemExit, match="not a collection record"):
        collection.kept_tasks(path, ["dribble"])
