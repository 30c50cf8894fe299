"""The payoff table's exponentially weighted win probabilities, and openskill ratings."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from league import ratings
from league.payoff import PayoffConfig, PayoffTable
from league.ratings import Rating, RatingConfig


def _table(results, **config) -> PayoffTable:
    table = PayoffTable(PayoffConfig(**config))
    for outcome in results:
        table.add("A", "B", outcome)
    return table


def test_payoff_is_the_decayed_mean_with_its_prior():
    # rate 0.1, two prior games at 0.5: weights of W, W, L are 0.81, 0.9, 1
    table = PayoffTable(PayoffConfig(rate=0.1, prior=0.5, prior_games=2.0))
    assert table.win_prob("A", "B") == 0.5  # unseen: the prior
    table.add("A", "B", "a")
    assert table.win_prob("A", "B") == pytest.approx((1 + 1) / (2 + 1))  # 2/3
    table.add("A", "B", "a")
    assert table.win_prob("A", "B") == pytest.approx((1 + 1.9) / (2 + 1.9))  # 0.743590
    table.add("B", "A", "a")  # B wins, seen from B's side
    assert table.win_prob("A", "B") == pytest.approx((1 + 1.71) / (2 + 2.71))  # 0.575372
    assert table.win_prob("B", "A") == pytest.approx(1 - 2.71 / 4.71)
    assert table.games("A", "B") == table.games("B", "A") == 3
    assert table.win_prob("A", "A") == 0.5 and table.games("A", "A") == 0


def test_payoff_without_prior_games_is_the_results_alone():
    # rate 0.5: weights of W, L, L are 0.25, 0.5, 1 -> 0.25 / 1.75
    assert _table("abb", rate=0.5, prior_games=0.0).win_prob("A", "B") == pytest.approx(1 / 7)
    assert _table("a", rate=0.5, prior_games=0.0).win_prob("A", "B") == 1.0
    assert _table("", prior=0.3, prior_games=0.0).win_prob("A", "B") == 0.3


def test_draws_are_left_out_or_count_half():
    excluded = _table(["a", "draw", "draw"], rate=1.0, prior_games=0.0)
    assert excluded.win_prob("A", "B") == 1.0 and excluded.games("A", "B") == 1
    half = _table(["a", "draw"], rate=1.0, prior_games=0.0, draws="half")
    assert half.win_prob("A", "B") == 0.5 and half.games("A", "B") == 2
    half = _table(["a", "draw"], rate=0.5, prior_games=0.0, draws="half")
    assert half.win_prob("A", "B") == pytest.approx((0.5 * 1 + 0.5) / 1.5)


def test_payoff_follows_a_registry_incrementally():
    matches = [SimpleNamespace(id=i, a="A", b="B", outcome=o)
               for i, o in enumerate("abaab", start=1)]
    whole = PayoffTable()
    assert whole.add_matches(matches) == 5 and whole.last_id == 5
    parts = PayoffTable()
    parts.add_matches(matches[:2])
    assert parts.add_matches(matches) == 3  # the first two are skipped
    assert parts.win_prob("A", "B") == whole.win_prob("A", "B")
    m = whole.matrix(["A", "B", "C"])
    assert m[0, 1] == pytest.approx(whole.win_prob("A", "B"))
    assert m[1, 0] == pytest.approx(1 - m[0, 1])
    assert all(m[i, i] != m[i, i] for i in range(3)) and m[0, 2] != m[0, 2]  # NaN: no games
    with pytest.raises(ValueError, match="outcome"):
        whole.add("A", "B", "won")


def test_a_win_moves_the_winner_up_and_both_sigmas_down():
    config = RatingConfig()
    start = ratings.initial(config)
    winner, loser = ratings.update(config, start, start, "a")
    assert winner.mu > start.mu > loser.mu
    assert winner.mu - start.mu == pytest.approx(start.mu - loser.mu)
    assert winner.sigma < start.sigma and loser.sigma < start.sigma
    b_wins = ratings.update(config, start, start, "b")
    assert b_wins == (loser, winner)
    # an upset moves the ratings further than the expected result
    strong, weak = Rating(35.0, 3.0), Rating(15.0, 3.0)
    expected = ratings.update(config, strong, weak, "a")
    upset = ratings.update(config, strong, weak, "b")
    assert strong.mu - upset[0].mu > expected[0].mu - strong.mu
    assert ratings.win_probability(config, strong, weak) > 0.9


def test_ties_draws_and_self_play():
    config = RatingConfig()
    assert not ratings.is_rated(config, "A", "B", "draw")
    assert ratings.is_rated(RatingConfig(draws="tie"), "A", "B", "draw")
    assert not ratings.is_rated(config, "A", "A", "a")
    a, b = ratings.update(config, Rating(30.0, 5.0), Rating(20.0, 5.0), "draw")
    assert 20 < b.mu < a.mu < 30  # a tie pulls the means together
    with pytest.raises(ValueError, match="outcome"):
        ratings.is_rated(config, "A", "B", "won")


def test_replay_rates_in_order_and_bradley_terry_agrees_in_direction():
    matches = [("A", "B", "a"), ("A", "C", "a"), ("B", "C", "a"), ("A", "B", "draw"),
               ("C", "C", "a")]
    for config in (RatingConfig(), RatingConfig(model="bradley_terry")):
        final = ratings.replay(config, "ABC", matches)
        assert final["A"].mu > final["B"].mu > final["C"].mu
        ranked = sorted(final, key=lambda n: -final[n].conservative(config.z))
        assert ranked == ["A", "B", "C"]
    assert Rating(25.0, 25 / 3).conservative() == pytest.approx(0.0)
