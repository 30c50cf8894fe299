"""``soccer-marl league population``: a main agent and a main exploiter trained at once on one
registry, in processes of their own and as actors on a local Ray of 2 CPUs; run again, each
resumes; a bad population config is a one-line error naming what is wrong."""

from __future__ import annotations

import pytest
import yaml

from league.population import LOG, load_population, plan, run_population
from league.registry import Registry
from soccer_marl import cli
from soccer_marl.config import ConfigError

TINY = "league/population-tiny.yaml"


def _check(db, main: str = "main", exploiter: str = "exploiter") -> None:
    """Both learners and their snapshots in the one registry, each with its role; the
    exploiter's league games only against main agents."""
    with Registry(db, create=False) as registry:
        assert registry.integrity_check() == "ok"
        members = {m.name: m for m in registry.members()}
        assert members[main].role == "main" and members[exploiter].role == "main_exploiter"
        assert members[f"{main}-g1"].role == "main"
        assert members[f"{exploiter}-g1"].role == "main_exploiter"
        games = [m for m in registry.matches() if m.a == exploiter]
        assert games and all(members[m.b].role == "main" for m in games)


def test_a_population_trains_in_processes_and_resumes(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["league", "population", TINY]) == 0
    out = capsys.readouterr().out
    assert "main main starts" in out and "main_exploiter exploiter starts" in out
    assert "population: main done" in out and "population: exploiter done" in out
    _check(tmp_path / "population-tiny" / "league.sqlite")
    for learner in ("main", "exploiter"):
        card = yaml.safe_load((tmp_path / "population-tiny" / learner / "run.yaml").read_text())
        assert card["steps"] == 128
        assert (tmp_path / "population-tiny" / learner / LOG).read_text()
    assert cli.main(["league", "population", TINY]) == 0  # again: both resume
    assert "main main resumes" in capsys.readouterr().out
    changed = load_population(TINY)  # a learner's config file changed since: refused
    data = yaml.safe_load((tmp_path / "population-tiny" / "main" / "league.yaml").read_text())
    data["train"]["algorithm"]["learning_rate"] *= 2
    (tmp_path / "changed.yaml").write_text(yaml.safe_dump(data))
    path = tmp_path / "population.yaml"
    path.write_text(yaml.safe_dump({"registry": changed.registry, "learners": [
        {"out": "population-tiny/main", "config": str(tmp_path / "changed.yaml")}]}))
    assert cli.main(["league", "population", str(path)]) != 0
    assert "train.algorithm.learning_rate" in capsys.readouterr().err


def test_a_population_trains_as_ray_actors(tmp_path, monkeypatch):
    ray = pytest.importorskip("ray")
    monkeypatch.chdir(tmp_path)
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
    try:
        results = run_population(plan(load_population(TINY)), ray="auto", log=lambda _: None)
    finally:
        ray.shutdown()
    assert [(r.name, r.code) for r in results] == [("main", 0), ("exploiter", 0)]
    assert all(r.card is not None and r.card["steps"] == 128 for r in results)
    _check(tmp_path / "population-tiny" / "league.sqlite")
    assert "snapshot exploiter-g1 joined" in (tmp_path / "population-tiny" / "exploiter"
                                              / LOG).read_text()


@pytest.mark.parametrize("data, message", [
    ({"registry": "l.sqlite", "learners": []}, "at least one learner"),
    ({"learners": [{"out": "a"}, {"out": "a"}]}, "same folder"),
    ({"learners": [{"out": "a", "role": "boss"}]}, "role must be one of"),
    ({"learners": [{"out": "a", "sed": 1}]}, "seed"),
    ({"learnrs": [{"out": "a"}]}, "learners"),
    ({"learners": {"out": "a"}}, "must be a list"),
])
def test_a_bad_population_is_a_clear_error(tmp_path, data, message):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=message):
        load_population(path)


def test_two_learners_with_one_member_name_are_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump({"registry": "l.sqlite", "learners": [
        {"out": "a/main", "config": "league/train-tiny.yaml"},
        {"out": "b/main", "config": "league/train-tiny.yaml", "role": "main_exploiter"}]}))
    assert cli.main(["league", "population", str(path)]) != 0
    assert "two learners would be member 'main'" in capsys.readouterr().err


def test_the_shipped_population_is_a_residual_main_agent_beside_its_main_exploiter(
        tmp_path, monkeypatch):
    from league.population import DEFAULT_POPULATION
    from league.suite import SUITE

    monkeypatch.chdir(tmp_path)
    main, exploiter = plan(load_population(DEFAULT_POPULATION))
    assert (main.config.role, exploiter.config.role) == ("main", "main_exploiter")
    assert main.config.registry == exploiter.config.registry
    for learner in (main, exploiter):
        assert learner.config.train.env["action_base"] == "scripted" and not learner.resume
        assert set(SUITE) | {"ppo-dribble"} <= set(learner.config.league.permanent)
    assert exploiter.config.reset.on_snapshot and main.config.suite.enabled
