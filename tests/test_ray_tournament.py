"""Tournaments on Ray (``--ray``): on a local Ray of 2 CPUs the episodes are the local
processes' to the last figure for the same seeds, through the Python API and the command line;
policy files reach actors that cannot see them; without ray, ``--ray`` is a one-line error."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from league.episodes import EpisodeRunner, EpisodeSpec
from league.tournament import TournamentConfig, run
from soccer_marl import cli

ENV = {"max_steps": 10}  # short episodes


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray with 2 CPUs for the module's tests, shut down after them."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def member(tmp_path_factory):
    """A learned policy file (a tiny TorchScript export)."""
    import torch

    from soccer_marl.training.export import _write_torchscript

    path = tmp_path_factory.mktemp("member") / "member.pt"
    torch.manual_seed(0)
    _write_torchscript(torch.nn.Sequential(torch.nn.Linear(17, 3), torch.nn.Tanh()), path,
                       {"task": "dribble", "normalized_actions": True})
    return str(path)


def test_ray_plays_the_local_tournament(local_ray, member, tmp_path):
    policies = ["scripted", "random", member]
    local = run(policies, TournamentConfig(episodes=2, seed=3, workers=1, env=ENV,
                                           progress=False), round_robin=True)
    on_ray = run(policies, TournamentConfig(episodes=2, seed=3, workers=2, env=ENV,
                                            progress=False, ray="auto"), round_robin=True)
    assert on_ray.results == local.results and len(local.results) == 6
    assert on_ray.crosstable() == local.crosstable()
    # the command line: the same figures
    out = {}
    for engine in ([], ["--ray", "auto"]):
        path = tmp_path / f"{'ray' if engine else 'local'}.json"
        assert cli.main(["tournament", "scripted", "frozen", "--episodes", "2", "--max-steps",
                         "10", "--workers", "1", "--seed", "5", "--no-db", "--no-progress",
                         "--json", str(path), *engine]) == 0
        out[bool(engine)] = json.loads(path.read_text())["pairs"]
    assert out[True] == out[False]


def test_policy_files_travel_to_actors_that_cannot_see_them(local_ray, member):
    from league.ray_engine import EpisodeActor

    # a sha256 the actor's file does not have: it plays the bytes it was sent
    data = local_ray.put(Path(member).read_bytes())
    actor = EpisodeActor(ENV, {member: ("0" * 64, data)})
    assert actor.paths[member] != member
    spec = EpisodeSpec(0, 11, member, "scripted", "red")
    (shipped,) = actor.play([spec])
    assert shipped.spec == spec  # reported under the spec as given
    runner = EpisodeRunner(ENV)
    assert shipped == runner.play(spec)
    runner.close()


def test_ray_missing_is_a_one_line_error(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails
    assert cli.main(["tournament", "scripted", "frozen", "--episodes", "2", "--no-db",
                     "--ray", "auto"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("soccer-marl: error: --ray needs ray, which is not installed")
    assert "pip install -e '.[ray]'" in err and "\n" not in err
