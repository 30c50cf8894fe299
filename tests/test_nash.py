"""Nash averaging on known games: the solver, the empirical payoff, the league table's columns."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from league.nash import empirical_win_probs, game_value, max_entropy_nash, nash_averaging

RPS = np.array([[0.0, -1.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]])


def test_rock_paper_scissors_gives_the_uniform_mixture():
    weights, value = max_entropy_nash(RPS)
    assert weights == pytest.approx(np.full(3, 1 / 3), abs=1e-6) and value == pytest.approx(0.0)


def test_a_dominated_member_gets_no_weight():
    # a, b, c play rock-paper-scissors; d loses to all three
    x = np.array([[0.5, 0.2, 0.8, 0.9], [0.8, 0.5, 0.2, 0.9], [0.2, 0.8, 0.5, 0.9],
                  [0.1, 0.1, 0.1, 0.5]])
    result = nash_averaging("abcd", x)
    assert result.weights == pytest.approx([1 / 3, 1 / 3, 1 / 3, 0.0], abs=1e-6)
    assert result.score("d") == pytest.approx(-0.4) and result.score("a") == pytest.approx(0.0)
    assert result.weights.sum() == pytest.approx(1.0)


def test_a_copied_member_shares_its_weight_and_a_transitive_league_crowns_its_best():
    copied = np.array([[0, 0, -1, 1], [0, 0, -1, 1], [1, 1, 0, -1], [-1, -1, 1, 0]], float)
    weights, _ = max_entropy_nash(copied)
    assert weights == pytest.approx([1 / 6, 1 / 6, 1 / 3, 1 / 3], abs=1e-5)
    chain = nash_averaging("abc", np.array([[0.5, 0.7, 0.9], [0.3, 0.5, 0.7],
                                            [0.1, 0.3, 0.5]]))
    assert chain.weights == pytest.approx([1.0, 0.0, 0.0], abs=1e-6)
    assert chain.scores == pytest.approx([0.0, -0.2, -0.4])


def test_the_game_value_of_a_matrix_game():
    value, mixture = game_value(np.array([[3.0, -1.0], [-2.0, 1.0]]))
    assert value == pytest.approx(1 / 7) and mixture == pytest.approx([3 / 7, 4 / 7])


def test_empirical_win_probs_count_decisive_matches_only():
    matches = [SimpleNamespace(a="x", b="y", outcome=o) for o in ("a", "a", "b", "draw")]
    matches.append(SimpleNamespace(a="y", b="x", outcome="b"))  # x wins as B
    p = empirical_win_probs(["x", "y", "z"], matches)
    assert p[0, 1] == pytest.approx(0.75) and p[1, 0] == pytest.approx(0.25)
    assert np.isnan(p[0, 2]) and np.isnan(p[0, 0])


def test_bad_payoffs_are_refused():
    with pytest.raises(ValueError, match="square"):
        max_entropy_nash(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="finite"):
        max_entropy_nash(np.array([[0.0, np.inf], [-np.inf, 0.0]]))
    with pytest.raises(ValueError, match="2 x 2"):
        nash_averaging("ab", np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        nash_averaging("ab", np.array([[0.5, 1.5], [-0.5, 0.5]]))


def test_the_league_table_prints_the_nash_mixture(tmp_path, capsys):
    from league.registry import Match, Registry
    from soccer_marl import cli

    path = tmp_path / "league.sqlite"
    with Registry(path) as registry:
        for name in ("rock", "paper", "scissors", "mud"):
            registry.add_member(name, "frozen", kind="permanent")
        games = [("paper", "rock"), ("scissors", "paper"), ("rock", "scissors"),
                 ("rock", "mud"), ("paper", "mud"), ("scissors", "mud")]
        registry.record_matches([Match(f"k{i}", a, b, "a", "dribble")
                                 for i, (a, b) in enumerate(games)])
    assert cli.main(["league", "table", "--league", str(path)]) == 0
    out = capsys.readouterr().out
    assert "Nash weight" in out and "Nash score" in out
    row = next(line for line in out.splitlines() if " mud " in line)
    assert row.split()[-2:] == ["0.000", "-0.500"]
