"""``soccer-marl tournament`` and ``soccer-marl replay`` (registered by ``soccer_marl.cli``)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from league.db import DEFAULT_DB

POLICY_HELP = ("policies: built-in names (frozen, scripted, straight, random), "
               "'package.module:factory' or checkpoint paths")


def _fail(message: str) -> int:
    print(f"soccer-marl: error: {message}", file=sys.stderr)
    return 2


def _tournament(args: argparse.Namespace) -> int:
    from league.db import EpisodeDB
    from league.stats import format_crosstable, format_match
    from league.tournament import TournamentConfig, run

    round_robin = args.round_robin is not None
    if round_robin and args.policies:
        return _fail("give the policies either as A B or after --round-robin, not both")
    policies = args.round_robin if round_robin else args.policies
    if not round_robin and len(policies) != 2:
        return _fail(f"a match needs two policies, A and B (got {len(policies)}); use "
                     f"--round-robin P1 P2 ... for more")
    env = {} if args.max_steps is None else {"max_steps": args.max_steps}
    config = TournamentConfig(episodes=args.episodes, seed=args.seed, workers=args.workers,
                              env=env, progress=not args.no_progress)
    command = " ".join(["soccer-marl", *getattr(args, "argv", sys.argv[1:])])
    from soccer_marl.bench.common import machine_info

    meta = {"command": command, "machine": machine_info()}  # with the episodes, for replays
    db = None if args.no_db else EpisodeDB(args.db)
    try:
        result = run(policies, config, round_robin=round_robin, db=db, meta=meta)
        ids = [] if db is None else db.episode_ids(result.tournament_id)
    except (ValueError, FileNotFoundError) as exc:
        return _fail(str(exc))
    finally:
        if db is not None:
            db.close()
    print(f"{result.kind.replace('_', ' ')}: {len(result.results)} episodes in "
          f"{result.wall_seconds:.1f} s with {config.workers} worker(s), seed {config.seed}")
    for (a, b), stats in result.pairs.items():
        print(f"\n{a} (A) against {b} (B):")
        print(format_match(stats))
    if round_robin:
        print("\n" + format_crosstable(policies, result.pairs))
    if ids:
        print(f"\nepisodes stored in {args.db} as tournament {result.tournament_id}, episode "
              f"ids {ids[0]}-{ids[-1]}; replay one with: soccer-marl replay --db {args.db} "
              f"--episode ID")
    if args.json:
        from soccer_marl.bench.common import write_json_atomic

        write_json_atomic(args.json, record(result, command))
        print(f"wrote {args.json}")
    return 0


def record(result: Any, command: str) -> dict[str, Any]:
    """A tournament's JSON record: its figures, the command and the machine."""
    from soccer_marl.bench import common

    return {**result.to_dict(), "command": command, "machine": common.machine_info()}


def _replay(args: argparse.Namespace) -> int:
    from league.replay import describe, replay

    try:
        r = replay(args.db, args.episode, args.video, args.fps, args.width, args.height)
    except (KeyError, FileNotFoundError, ValueError) as exc:
        return _fail(str(exc).strip("'\""))
    print(f"episode {r.episode_id} (tournament {r.tournament_id}, index {r.stored.spec.index}, "
          f"seed {r.stored.spec.seed})")
    print(f"  stored:   {describe(r.stored)}")
    print(f"  replayed: {describe(r.replayed)}")
    if r.video is not None:
        print(f"wrote {r.video['path']}: {r.video['frames']} frames at {r.video['fps']:.0f} fps")
    if not r.matches:
        print("the replay differs from the stored episode", file=sys.stderr)
        return 1
    print("the replay matches the stored episode")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``tournament`` and ``replay`` to the top-level parser."""
    from league.tournament import default_workers

    t = sub.add_parser("tournament", help="head-to-head dribble episodes between policies: "
                                          "the paper's metric M, Table 5, an episode database")
    t.add_argument("policies", nargs="*", metavar="POLICY", help=f"A and B; {POLICY_HELP}")
    t.add_argument("--round-robin", nargs="+", metavar="POLICY",
                   help="play every pair of these policies and print a crosstable of M")
    t.add_argument("--episodes", type=int, default=500,
                   help="episodes per pair, even: each spawn is played with sides swapped")
    t.add_argument("--workers", type=int, default=default_workers(),
                   help="processes (default: one per core)")
    t.add_argument("--seed", type=int, default=0, help="tournament seed: every episode's seed")
    t.add_argument("--max-steps", type=int, help="episode time limit in policy steps "
                                                 "(default: the dribble config's, 3000)")
    t.add_argument("--db", default=DEFAULT_DB, help="SQLite episode database")
    t.add_argument("--no-db", action="store_true", help="do not store the episodes")
    t.add_argument("--json", help="write the results to this file")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    t.set_defaults(func=_tournament)

    r = sub.add_parser("replay", help="replay a stored tournament episode (and record it)")
    r.add_argument("--db", default=DEFAULT_DB, help="SQLite episode database")
    r.add_argument("--episode", type=int, required=True, help="the episode's database id")
    r.add_argument("--video", help="also write the episode to this .mp4 or .gif")
    r.add_argument("--fps", type=float, default=25.0)
    r.add_argument("--width", type=int, default=640)
    r.add_argument("--height", type=int, default=480)
    r.set_defaults(func=_replay)
