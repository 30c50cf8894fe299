"""Issue 36's team figure: a learned 2v2 team (one shared policy on both players) against the
scripted team, on goal difference per game.

The team (default the shipped ``ppo-soccer`` on both players, each seeing the game through the
1v1 view of :func:`soccer_marl.tasks.game.game_duel_view`) plays ``--episodes`` 2v2 games (200
by default) on the 1v1 pitch against two scripted players (``scripted-player``), in a
head-to-head tournament (``league.tournament`` with ``{"task": "game", "team_size": 2}``:
sides swapped in pairs of the same spawn, the game's 60 s limit). A fall ends a 2v2 game as it
ends a 1v1 one.

Aim (issue 36): the learned team's mean goal difference per game is above 0 (its 95 % interval
is reported beside it).

Writes ``runs/benchmarks/soccer_teams.json``, or with ``--record``
``benchmarks/results/soccer_teams.json``.

Usage::

    python benchmarks/soccer_teams.py --record
    python benchmarks/soccer_teams.py runs/train/ppo-game-seed0/policy.pt --episodes 40
"""

from __future__ import annotations

import sys
from argparse import ArgumentParser
from pathlib import Path
from typing import Any

from soccer_marl.arguments import output_dir
from soccer_marl.bench.common import check_aims, machine_info
from soccer_marl.files import write_json_atomic

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results"
OPPONENT = "scripted-player"
ENV = {"task": "game", "team_size": 2}
AIMS = {"goal_difference": (1e-12, None)}


def main(argv: list[str] | None = None) -> int:
    from league.stats import format_match
    from league.tournament import TournamentConfig, run

    parser = ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("policy", nargs="?", default="ppo-soccer",
                        help="the policy both players of the learned team play (default: "
                             "ppo-soccer)")
    parser.add_argument("--episodes", type=int, default=200, help="games (even)")
    parser.add_argument("--seed", type=int, default=0, help="tournament seed")
    parser.add_argument("--workers", type=int, default=2, help="processes")
    parser.add_argument("--record", action="store_true",
                        help="write benchmarks/results/soccer_teams.json")
    parser.add_argument("--out-dir", type=output_dir, default=Path("runs/benchmarks"),
                        help="folder for the result (without --record)")
    args = parser.parse_args(argv)
    if args.episodes < 2 or args.episodes % 2:
        parser.error(f"--episodes must be even and at least 2, got {args.episodes}")
    out = (RESULTS if args.record else args.out_dir) / "soccer_teams.json"

    config = TournamentConfig(episodes=args.episodes, seed=args.seed, workers=args.workers,
                              env=dict(ENV), progress=False)
    stats = run([args.policy, OPPONENT], config).stats
    print(f"{args.policy} x2 (A) against {OPPONENT} x2 (B):\n{format_match(stats)}")
    match: dict[str, Any] = stats.to_dict()
    aims = check_aims({"goal_difference": match["goal_difference"]}, AIMS)
    result = {"policy": args.policy, "opponent": OPPONENT, "env": ENV, "episodes": args.episodes,
              "seed": args.seed, "match": match, "aims": aims,
              "command": " ".join(["python benchmarks/soccer_teams.py",
                                   *(sys.argv[1:] if argv is None else argv)]),
              "machine": machine_info()}
    print(f"goal difference per game {match['goal_difference']:+.3f} "
          f"[{match['goal_difference_ci_low']:+.3f}, {match['goal_difference_ci_high']:+.3f}]"
          f" ({match['goals_for']} to {match['goals_against']}): aim above 0 "
          f"{'met' if aims['goal_difference']['met'] else 'NOT met'}")
    write_json_atomic(out, result)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
