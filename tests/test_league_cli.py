"""``soccer-marl league ...`` on a small registry, ``soccer-marl tournament --league``, and bad
input: one line, exit status 2."""

from __future__ import annotations

import pytest

from league.db import EpisodeDB
from league.episodes import EpisodeResult, EpisodeSpec
from league.registry import Match, Registry
from soccer_marl import cli


def _run(capsys, *argv: str) -> str:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


@pytest.fixture
def league(tmp_path, capsys):
    """A registry made by the commands: the permanent members and a lineage of two."""
    db = tmp_path / "league.sqlite"
    _run(capsys, "league", "init", "--league", db)
    _run(capsys, "league", "add", "v1", "straight", "--kind", "learned", "--steps", "1000",
         "--league", db)
    _run(capsys, "league", "add", "v2", "straight=0.7", "--kind", "learned", "--steps", "2000",
         "--parent", "v1", "--league", db)
    with Registry(db) as reg:
        reg.record_matches(Match(f"m{i}", a, b, "a", "dribble") for i, (a, b) in enumerate(
            [("v2", "frozen")] * 6 + [("scripted", "v2")] * 3 + [("v1", "frozen")]))
    return db


def test_table_ranks_by_conservative_rating(league, capsys):
    out = _run(capsys, "league", "table", "--league", league)
    lines = out.splitlines()
    assert lines[0].split()[:3] == ["rank", "member", "kind"]
    order = [line.split()[1] for line in lines[2:6]]
    assert order.index("v2") < order.index("v1") and order[-1] == "frozen"
    assert "v2" in out and "1000" in out and "6-0-3" in out  # v2: 6 wins, 3 losses
    assert "4 members, 10 matches" in out


def test_opponents_shows_the_pfsp_probabilities(league, capsys):
    out = _run(capsys, "league", "opponents", "v2", "--league", league, "--draw", "50",
               "--seed", "1")
    rows = {line.split()[0]: line.split() for line in out.splitlines()[2:6]}
    assert rows["v2"][-1] == "0.3500"  # the latest self
    # the learner loses to scripted (x < 0.5) and beats frozen: scripted is drawn more
    assert float(rows["scripted"][-1]) > float(rows["v1"][-1]) > float(rows["frozen"][-1])
    assert sum(float(r[-1]) for r in rows.values()) == pytest.approx(1.0, abs=2e-4)
    assert "50 draws (seed 1)" in out


def test_plot_writes_the_figure(league, capsys, tmp_path):
    out = _run(capsys, "league", "plot", "--league", league, "--out", tmp_path / "figs" / "l.png")
    assert "wrote" in out
    assert (tmp_path / "figs" / "l.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_import_and_rerate(league, capsys, tmp_path):
    episodes = tmp_path / "episodes.sqlite"
    with EpisodeDB(episodes) as db:
        tid = db.create_tournament("match", ["scripted", "v1"], 0, 2, {})
        db.add_episodes(tid, [EpisodeResult(EpisodeSpec(0, 5, "scripted", "v1"), "dribbled",
                                            "opponent_dribbled", 80, 8.0, 0.0, 0.0)])
    out = _run(capsys, "league", "import-tournament", episodes, "--league", league)
    assert "1 new matches, 0 already there" in out
    out = _run(capsys, "league", "import-tournament", episodes, "--league", league, "--tournament",
               str(tid))
    assert "0 new matches, 1 already there" in out
    # the same episode as played by another member contradicts the stored one
    assert cli.main(["league", "import-tournament", str(episodes), "--league", str(league),
                     "--as", "v1=v2"]) == 2
    assert "already stored with another result" in capsys.readouterr().err
    out = _run(capsys, "league", "rerate", "--league", league)
    assert "rated 11 matches again for 4 members" in out


def test_tournament_results_update_the_league(tmp_path, capsys):
    db, league = tmp_path / "t.sqlite", tmp_path / "league.sqlite"
    out = _run(capsys, "tournament", "scripted", "frozen", "--episodes", "2", "--max-steps", "40",
               "--workers", "1", "--no-progress", "--db", db, "--league", league)
    assert "2 new matches, 0 already there; added members scripted, frozen" in out
    with Registry(league) as reg:
        assert {m.name for m in reg.members()} == {"scripted", "frozen"}
        assert reg.match_count() == 2 and reg.integrity_check() == "ok"


@pytest.fixture
def files(tmp_path):
    (tmp_path / "notes.txt").write_text("not a database\n")
    (tmp_path / "typo.yaml").write_text("payoff:\n  rat: 0.1\n")
    EpisodeDB(tmp_path / "episodes.sqlite").close()
    with Registry(tmp_path / "league.sqlite") as reg:
        reg.add_member("frozen", "frozen", kind="permanent")
    return tmp_path


BAD_INPUT = {
    "no registry": (["league", "table", "--league", "{t}/none.sqlite"],
                    ["no league registry", "soccer-marl league init"]),
    "registry is a directory": (["league", "table", "--league", "{t}"], ["is a directory"]),
    "registry is a text file": (["league", "table", "--league", "{t}/notes.txt"],
                                ["not an SQLite file"]),
    "registry is an episode database": (["league", "table", "--league", "{t}/episodes.sqlite"],
                                        ["tournament episode database"]),
    "duplicate name": (["league", "add", "frozen", "random", "--league", "{t}/league.sqlite"],
                       ["already exists"]),
    "unknown policy": (["league", "add", "x", "nosuch", "--league", "{t}/league.sqlite"],
                       ["unknown policy 'nosuch'"]),
    "missing policy file": (["league", "add", "x", "{t}/missing.pt", "--league",
                             "{t}/league.sqlite"], ["missing.pt"]),
    "unknown parent": (["league", "add", "x", "random", "--parent", "frozn", "--league",
                        "{t}/league.sqlite"], ["unknown member 'frozn'", "did you mean"]),
    "negative steps": (["league", "add", "x", "random", "--steps", "-5", "--league",
                        "{t}/league.sqlite"], ["--steps", "at least 0"]),
    "unknown learner": (["league", "opponents", "frozn", "--league", "{t}/league.sqlite"],
                        ["did you mean 'frozen'"]),
    "plot suffix": (["league", "plot", "--league", "{t}/league.sqlite", "--out", "{t}/l.txt"],
                    ["--out", ".png"]),
    "config typo": (["league", "opponents", "frozen", "--league", "{t}/league.sqlite", "--config",
                     "{t}/typo.yaml"], ["--config", "did you mean 'payoff.rate'"]),
    "missing config": (["league", "init", "--league", "{t}/new.sqlite", "--config",
                        "{t}/none.yaml"], ["--config", "cannot read config"]),
    "missing episodes": (["league", "import-tournament", "{t}/none.sqlite", "--league",
                          "{t}/league.sqlite"], ["no episode database"]),
    "bad mapping": (["league", "import-tournament", "{t}/episodes.sqlite", "--as", "scripted",
                     "--league", "{t}/league.sqlite"], ["--as", "SPEC=NAME"]),
    "unknown tournament": (["league", "import-tournament", "{t}/episodes.sqlite",
                            "--tournament", "3", "--league", "{t}/league.sqlite"],
                           ["no tournament 3"]),
    "league without episodes": (["tournament", "scripted", "frozen", "--no-db", "--league",
                                 "{t}/league.sqlite"], ["--league", "--no-db"]),
    "league is not a registry": (["tournament", "scripted", "frozen", "--no-db", "--league",
                                  "{t}/notes.txt"], ["--league", "not an SQLite file"]),
    "league is an episode database": (["tournament", "scripted", "frozen", "--db",
                                       "{t}/t.sqlite", "--league", "{t}/episodes.sqlite"],
                                      ["tournament episode database"]),
}


@pytest.mark.parametrize("case", list(BAD_INPUT))
def test_bad_input_is_one_line(files, cli_error, case):
    argv, needles = BAD_INPUT[case]
    before = sorted(files.rglob("*"))
    cli_error([a.replace("{t}", str(files)) for a in argv], *needles)  # exit 2, one line
    assert sorted(files.rglob("*")) == before  # nothing made
    with Registry(files / "league.sqlite") as reg:
        assert [m.name for m in reg.members()] == ["frozen"] and reg.match_count() == 0
