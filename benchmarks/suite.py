"""Issue 33's figures: each trained dribble seed against the suite of opponents
(``league.suite``), per episode, the scripted dribbler's figures against the same opponents
beside it; the shipped ``ppo-dribble`` chosen by a rule fixed before the runs.

For every run folder given (default ``runs/train/ppo-dribble-seed0`` and ``seed1``, as made by
``soccer-marl train dribble --seed S``) its export ``policy.pt`` meets every opponent of
``league.suite.SUITE`` (frozen, scripted, blocker, random, pursuer, guard) in a tournament of
``--episodes`` episodes (sides swapped in pairs of the same spawn, the same seeds for every
policy), and the scripted dribbler under the paper's protocol over ``--paper-episodes``
(``soccer-marl eval dribble``: the learner attacks +x from the learner's spawn, the opponent
inside the environment and respawned). The reference, the scripted dribbler, meets the same
opponents with the same seeds once.

The shipping rule (fixed before the runs): the seed whose *worst* dribble rate over the suite
is highest (ties: more dribbles over the suite); ``--ship-best`` copies it to
``policies/shipped/ppo-dribble.pt`` with its run card. The shipped policy's figures are its
seed's: the same file on the same seeds plays the same episodes.

Aims (issue 33), per seed:

* against each hand-coded opponent and random requests (frozen, blocker, random, pursuer,
  guard): dribble rate at least 85 % (frozen: 95 %) and at most 5 points below the scripted
  dribbler's against the same opponent; time-outs at most 2 %; the learner's falls at most 5 %
  against frozen, 10 % against the rest;
* against the scripted dribbler: M at least 95 %, dribble rate at least 70 %, falls at most 7 %;
* under the paper's protocol against the scripted dribbler: M at least 90 %;
* trained in at most 60 minutes (its run card).

The results go to ``runs/benchmarks/suite.json`` (``--record``: the recorded
``benchmarks/results/suite.json``; ``--json`` any path).

Usage::

    python benchmarks/suite.py --record --ship-best
    python benchmarks/suite.py runs/train/my-run --episodes 100
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import yaml

from soccer_marl.bench import common

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "suite.json"
DEFAULT_OUT = Path("runs") / "benchmarks" / "suite.json"
DEFAULT_RUNS = [Path("runs") / "train" / f"ppo-dribble-seed{s}" for s in range(2)]
SHIPPED = "ppo-dribble"
SHIPPED_DIR = REPO / "policies" / "shipped"
#: The lowest dribble rate against each hand-coded opponent (and random requests).
DRIBBLE_RATE = {"frozen": 0.95, "blocker": 0.85, "random": 0.85, "pursuer": 0.85,
                "guard": 0.85}
#: The most the learner's dribble rate may fall short of the reference's (5 points).
BELOW_REFERENCE = 0.05
TIME_OUTS = 0.02
FALLS = {"frozen": 0.05}  # the rest: FALLS_ELSE
FALLS_ELSE = 0.10
SCRIPTED_AIMS = {"m": (0.95, None), "dribble_rate": (0.70, None), "fall_rate": (None, 0.07)}
PAPER_AIMS = {"m": (0.90, None)}
WALL_AIMS = {"wall_minutes": (None, 60.0)}


def opponent_aims(opponent: str, figures: dict[str, Any],
                  reference: dict[str, Any] | None) -> dict[str, dict[str, Any]]:
    """The aims of one row of the suite (the policy's figures against ``opponent``, the
    reference's beside them), checked."""
    player = figures["player"]
    values = {"dribble_rate": player["dribble_rate"], "fall_rate": player["fall_rate"],
              "time_out_rate": figures["time_out_rate"], "m": figures["m"]}
    if opponent == "scripted":
        return common.check_aims(values, SCRIPTED_AIMS)
    aims = {"dribble_rate": (DRIBBLE_RATE[opponent], None), "time_out_rate": (None, TIME_OUTS),
            "fall_rate": (None, FALLS.get(opponent, FALLS_ELSE))}
    if reference is not None:
        ref = reference["player"]["dribble_rate"]
        values["below_reference"] = ref - player["dribble_rate"]
        aims["below_reference"] = (None, BELOW_REFERENCE)
    return common.check_aims(values, aims)


def worst_key(seed: dict[str, Any]) -> tuple[float, int]:
    """The shipping rule's key: the worst dribble rate over the suite, then the dribbles."""
    rows = seed["suite"]["opponents"].values()
    return (seed["suite"]["worst_dribble_rate"],
            sum(r["policy"]["player"]["dribbles"] for r in rows))


def main(argv: list[str] | None = None) -> int:
    from league.stats import MatchStats
    from league.suite import REFERENCE, SUITE, SuiteConfig, format_suite, run_suite
    from soccer_marl.evaluation.dribble import evaluate, format_summary, summarize

    parser = common.training_runs_parser(__doc__.split("\n\n")[0], DEFAULT_RUNS)
    parser.add_argument("--episodes", type=int, default=500,
                        help="episodes of each policy against each opponent")
    parser.add_argument("--paper-episodes", type=int, default=500,
                        help="episodes of each seed under the paper's protocol")
    parser.add_argument("--max-steps", type=int, default=None,
                        help="policy steps per episode (default: the dribble config's, 3000)")
    args, out = common.parse_seed_args(parser, argv, RESULTS, DEFAULT_OUT)
    if args.episodes < 2 or args.episodes % 2:
        parser.error(f"--episodes must be even and at least 2, got {args.episodes}")

    command = " ".join(["python", "benchmarks/suite.py",
                        *(argv if argv is not None else sys.argv[1:])])
    env = {} if args.max_steps is None else {"max_steps": args.max_steps}
    config = SuiteConfig(episodes=args.episodes, seed=args.seed, workers=args.workers, env=env)
    others = [o for o in SUITE if o != REFERENCE]
    print(f"the reference, {REFERENCE}, against {', '.join(others)}")
    reference = run_suite(REFERENCE, config, others, reference=None)
    played: dict[str, MatchStats] = reference.matches
    result: dict[str, Any] = {"command": command, "seed": args.seed,
                              "episodes": args.episodes, "env": env,
                              "reference": reference.to_dict(),
                              "seeds": {}}
    for run_dir in args.run_dirs:
        card = yaml.safe_load((run_dir / "run.yaml").read_text())
        policy = str(run_dir / "policy.pt")
        print(f"\n{run_dir}: the suite")
        suite = run_suite(policy, config, SUITE, REFERENCE, played)
        print(format_suite(suite))
        paper = summarize(evaluate(policy, "scripted", args.paper_episodes, args.seed,
                                   args.workers, env, progress=False))
        print(format_summary(policy, "scripted", paper))
        data = suite.to_dict()
        seed: dict[str, Any] = {"suite": data, "paper_protocol_scripted": paper,
                                **common.run_card_figures(card)}
        seed["aims"] = {o: opponent_aims(o, row["policy"], row["reference"])
                        for o, row in data["opponents"].items()}
        seed["aims"]["paper_protocol"] = common.check_aims(paper, PAPER_AIMS)
        seed["aims"]["training"] = common.check_aims(seed, WALL_AIMS)
        result["seeds"][str(run_dir)] = seed
        print(f"{run_dir}: trained {card['steps']:,} steps in {card['wall_clock']}; worst "
              f"dribble rate {data['worst_dribble_rate']:.1%} ({data['worst_opponent']}); "
              + common.aims_line(seed))
    chosen = common.choose_and_ship(result, worst_key, args.ship_best, SHIPPED, SHIPPED_DIR,
                                    out)
    meeting = [d for d, s in result["seeds"].items() if not common.unmet(s)]
    print(f"best seed by the worst dribble rate over the suite: {chosen}; seeds meeting every "
          f"aim: {len(meeting)} of {len(result['seeds'])}")
    return 0 if len(meeting) >= 2 or (meeting and len(result["seeds"]) == 1) else 1


if __name__ == "__main__":
    sys.exit(main())
