"""benchmarks/selfplay.py: a tiny league run killed with SIGKILL mid-training (once it has
recorded matches after its latest checkpoint) and resumed, the kill's checks, tiny tournaments
imported into the registry, the ratings over the generations and the aims; a finished run
is not trained again; bad options end with one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from league.registry import Registry

REPO = Path(__file__).resolve().parent.parent
#: The longest the kill may wait for its moment, and a training command may take.
DEADLINE_S = 120


@pytest.fixture
def bench(monkeypatch, tmp_path, benchmark_script):
    """The script as a module, its recorded outputs redirected into ``tmp_path``."""
    module = benchmark_script("selfplay")
    monkeypatch.setattr(module, "RESULTS", tmp_path / "recorded" / "league.json")
    monkeypatch.setattr(module, "FIGURE", tmp_path / "recorded" / "league.png")
    monkeypatch.setattr(module, "POLL_S", 0.05)
    monkeypatch.setattr(module, "TRAIN_TIMEOUT_S", 2 * DEADLINE_S)
    monkeypatch.chdir(tmp_path)
    return module


def _within_the_deadline(kill_due):
    """The benchmark's own ``kill_due`` (a league match after the latest checkpoint), failing
    the test when its moment has not come in DEADLINE_S."""

    def due(run_dir: Path, registry: Path, elapsed: float, kill_after: float) -> bool:
        assert elapsed < DEADLINE_S, f"no league match after a checkpoint in {DEADLINE_S} s"
        return kill_due(run_dir, registry, elapsed, kill_after)

    return due


def _tiny_config(tmp_path: Path) -> Path:
    """The tiny league config with a snapshot every 160 steps and checkpoints every 4
    iterations (16 steps each): 4 generations in 640 steps."""
    config = yaml.safe_load((REPO / "configs" / "league" / "train-tiny.yaml").read_text())
    config["snapshots"]["every_steps"] = 160
    config["train"]["save_interval"] = 4
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def test_a_killed_league_run_resumes_and_the_benchmark_checks_it(bench, tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "kill_due", _within_the_deadline(bench.kill_due))
    run, db = tmp_path / "run", tmp_path / "league.sqlite"
    out = tmp_path / "league.json"
    argv = ["--config", str(_tiny_config(tmp_path)), "--out", str(run), "--db", str(db),
            "--steps", "640", "--kill-after", "1", "--episodes", "4", "--earlier-episodes",
            "2", "--max-steps", "20", "--workers", "1", "--episode-db",
            str(tmp_path / "tournaments.sqlite"), "--json", str(out), "--figure",
            str(tmp_path / "league.png")]
    assert bench.main(argv) == 1  # 640 steps are not an hour of training
    result = json.loads(out.read_text())
    assert result["command"] == "python benchmarks/selfplay.py " + " ".join(argv)
    assert result["machine"]["mujoco"]

    sessions = result["training"]["sessions"]
    assert [s["killed"] for s in sessions] == [True, False]
    assert "--out" in sessions[0]["command"] and "--resume" in sessions[1]["command"]
    assert result["training"]["steps"] == 640 and result["training"]["snapshots"] == 4
    assert result["training"]["resumes"] >= 1

    kill = result["kill"]
    before, after = kill["before"], kill["after"]
    assert kill["killed"] and kill["passed"] and before["passed"] and after["passed"]
    assert before["integrity"] == after["integrity"] == "ok"
    assert before["matches"] > 0 and before["checkpoints"] > 0 and before["policy_files"] > 0
    assert not before["bad_checkpoints"] and not before["temporary_files_left"]
    assert after["matches_before"] == after["keys_before_present_once"] == before["matches"]
    assert after["keys_lost"] == after["keys_twice"] == after["results_changed"] == []
    assert after["match_count_grew"] and after["matches"] > before["matches"]
    assert after["finished"] and not after["temporary_files"]
    assert "matches_before" not in kill  # kept in the run folder, not in the results
    assert len(json.loads((run / bench.KILL_RECORD).read_text())["matches_before"]) == \
        before["matches"]

    latest = result["latest"]
    assert latest["name"] == "run-g4" and latest["generation"] == 4
    matches = result["matches"]
    assert (matches["first"]["opponent"], matches["first"]["episodes"]) == ("run-g1", 4)
    assert (matches["scripted"]["opponent"], matches["scripted"]["episodes"]) == ("scripted", 4)
    assert [(m["opponent"], m["episodes"]) for m in matches["earlier"]] == [
        ("run-g2", 2), ("run-g3", 2)]
    assert [e["member"] for e in result["earlier_members"]] == ["run-g1", "run-g2", "run-g3"]
    with Registry(db, create=False) as registry:  # the tournaments rate the members too
        assert len(registry.match_keys("tournament:")) == 4 + 4 + 2 + 2
    ratings = result["ratings"]
    assert [g["generation"] for g in ratings["generations"]] == [1, 2, 3, 4]
    assert all(g["conservative"] == pytest.approx(g["mu"] - 3 * g["sigma"])
               for g in ratings["generations"])
    assert isinstance(ratings["rising"], bool) and ratings["learner"]["member"] == "run"

    aims = result["aims"]
    assert set(aims) == set(bench.AIMS)
    assert not aims["wall_minutes"]["met"] and aims["kill_checks_passed"]["met"]
    assert (tmp_path / "league.png").stat().st_size > 0
    assert not (tmp_path / "recorded").exists()

    # a finished run is not trained again; its kill stays on record; --record writes there
    def tournament(a, b, episodes, settings, db, registry, command):
        return {"latest": a.name, "opponent": b.name, "opponent_generation": b.generation,
                "opponent_steps": b.steps, "episodes": episodes, "decisive": episodes,
                "m": 0.75, "ci_low": 0.3, "ci_high": 0.95}

    monkeypatch.setattr(bench, "tournament", tournament)
    monkeypatch.setattr(bench, "run_training", lambda command: pytest.fail("trained again"))
    assert bench.main(["--out", str(run), "--skip-training", "--record"]) == 1
    recorded = json.loads(bench.RESULTS.read_text())
    assert recorded["training"]["skipped"] and recorded["kill"]["passed"]
    assert recorded["aims"]["m_vs_first"]["met"] and recorded["aims"]["m_vs_scripted"]["met"]
    assert recorded["aims"]["earlier_members_beating_latest"] == {
        "low": None, "high": 0, "value": 0, "met": True}
    assert bench.FIGURE.is_file()


def test_the_rank_correlation_of_the_ratings(bench):
    assert bench.spearman([1, 2, 3, 4], [20.0, 25.0, 24.0, 30.0]) == pytest.approx(0.8)
    assert bench.spearman([1, 2, 3], [3.0, 2.0, 1.0]) == pytest.approx(-1.0)
    assert bench.spearman([1, 2], [5.0, 5.0]) is None and bench.spearman([1], [2.0]) is None


@pytest.mark.parametrize(("argv", "needle"), [
    (["--episodes", "3"], "must be even"),
    (["--earlier-episodes", "0"], "must be at least 1"),
    (["--kill-after", "-5"], "--kill-after: must be at least 0"),
    (["--skip-training", "--out", "nowhere"], "no finished league run (run.yaml) in nowhere"),
    (["--json", "out.txt"], "must end in .json"),
    (["--record", "--json", "out.json"], "not allowed with argument"),
    (["--bogus"], "unrecognized arguments: --bogus"),
])
def test_a_bad_option_ends_with_one_line(bench, capsys, argv, needle):
    with pytest.raises(SystemExit) as exc:
        bench.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def _tiny_population(tmp_path: Path) -> Path:
    """A main agent and a main exploiter of the tiny config (4 generations each in 640
    steps) on one registry."""
    config = str(_tiny_config(tmp_path))
    path = tmp_path / "population.yaml"
    path.write_text(yaml.safe_dump({"registry": str(tmp_path / "pop.sqlite"), "learners": [
        {"out": str(tmp_path / "main"), "config": config, "role": "main", "steps": 640},
        {"out": str(tmp_path / "exploiter"), "config": config, "role": "main_exploiter",
         "seed": 1, "steps": 640}]}))
    return path


def test_a_killed_population_resumes_and_the_benchmark_judges_its_main_agent(
        bench, tmp_path, monkeypatch):
    real = bench.kill_due_population

    def due(planned, registry, elapsed, kill_after):
        assert elapsed < DEADLINE_S, f"no moment to kill the population in {DEADLINE_S} s"
        return real(planned, registry, elapsed, kill_after)

    monkeypatch.setattr(bench, "kill_due_population", due)
    monkeypatch.setattr(bench, "REPO", tmp_path / "repo")  # --ship writes under it (not a
    (tmp_path / "repo" / "policies" / "shipped").mkdir(parents=True)  # policies/ in the cwd)
    out = tmp_path / "selfplay.json"
    argv = ["--population", str(_tiny_population(tmp_path)), "--kill-after", "1", "--episodes",
            "2", "--earlier-episodes", "2", "--suite-episodes", "2", "--max-steps", "20",
            "--workers", "1", "--episode-db", str(tmp_path / "tournaments.sqlite"), "--json",
            str(out), "--figure", str(tmp_path / "selfplay.png"), "--ship"]
    assert bench.main(argv) == 1  # a tiny run meets few aims
    result = json.loads(out.read_text())
    sessions = result["training"]["sessions"]
    assert [s["killed"] for s in sessions] == [True, False]
    assert all("league population" in s["command"] for s in sessions)
    kill = result["kill"]
    assert kill["killed"] and kill["passed"], kill
    assert kill["before"]["checkpoints"] >= 2  # both learners' folders checked
    learners = result["training"]["learners"]
    assert {n: t["role"] for n, t in learners.items()} == {"main": "main",
                                                           "exploiter": "main_exploiter"}
    assert all(t["steps"] == 640 for t in learners.values())
    assert result["final"]["name"] == "main-g4"
    m = result["matches"]
    assert m["ppo_dribble"]["opponent"] == "ppo-dribble" and m["scripted"]["episodes"] == 2
    assert [r["opponent"] for r in m["earlier_main"]] == ["main-g1", "main-g2", "main-g3"]
    assert [r["opponent"] for r in m["exploiters"]] == [
        "exploiter-g1", "exploiter-g2", "exploiter-g3", "exploiter-g4", "exploiter"]
    assert set(result["nash"]["weights"]) == {f"main-g{n}" for n in (1, 2, 3, 4)}
    assert sum(result["nash"]["weights"].values()) == pytest.approx(1.0)
    assert set(result["suite"]["opponents"]) == {"frozen", "scripted", "blocker", "random",
                                                 "pursuer", "guard"}
    assert all(r["shipped_dribble_rate"] is not None
               for r in result["suite"]["opponents"].values())
    aims = result["aims"]
    assert set(aims) == set(bench.POPULATION_AIMS)
    assert aims["kill_checks_passed"]["met"] and not aims["main_generations"]["met"]
    shipped = tmp_path / "repo" / "policies" / "shipped"
    assert (shipped / "league-dribble.pt").read_bytes() == (
        tmp_path / "main" / "snapshots" / "main-g4.pt").read_bytes()
    card = yaml.safe_load((shipped / "league-dribble.run.yaml").read_text())
    assert card["shipped"]["member"] == "main-g4"
    assert card["shipped"]["parents"] == ["main-g3", "main-g2", "main-g1"]

    # run again: nothing trained, nothing played again (the cache), the same figures
    monkeypatch.setattr(bench, "run_training", lambda command: pytest.fail("trained again"))
    monkeypatch.setattr(bench, "tournament", lambda *a, **k: pytest.fail("played again"))
    again = tmp_path / "again.json"
    argv[argv.index(str(out))] = str(again)
    assert bench.main([a for a in argv if a != "--ship"]) == 1
    assert json.loads(again.read_text())["matches"] == result["matches"]
