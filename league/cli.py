"""``soccer-marl tournament`` and ``soccer-marl replay`` (registered by ``soccer_marl.cli``),
and through ``league.league_cli`` ``soccer-marl league``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from league.db import DEFAULT_DB
from soccer_marl.console import counted

POLICY_HELP = ("policies: registered names (the shipped ppo-dribble; frozen, scripted, blocker, "
               "pursuer, guard, random), 'package.module:factory' or policy files (checkpoint, "
               "TorchScript, ONNX, Stable-Baselines3 zip)")


def _fail(message: str) -> int:
    print(f"soccer-marl: error: {message}", file=sys.stderr)
    return 2


def _database(must_exist: bool) -> Any:
    """An argparse type: a path that can hold (or, with ``must_exist``, holds) an episode
    database."""
    from league.db import check_database_path

    def database(text: str) -> Path:
        try:
            return check_database_path(text, must_exist)
        except (ValueError, OSError) as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return database


def _tournament(args: argparse.Namespace) -> int:
    from league.tournament import TournamentConfig, default_workers, resume, run
    from soccer_marl.arguments import command_line
    from soccer_marl.bench.common import machine_info

    round_robin = args.round_robin is not None
    if args.resume is not None:
        given = [name for name, value in (("POLICY", args.policies),
                                          ("--round-robin", args.round_robin),
                                          ("--episodes", args.episodes), ("--seed", args.seed),
                                          ("--max-steps", args.max_steps),
                                          ("--team-size", args.team_size),
                                          ("--task", args.task),
                                          ("--no-db", args.no_db or None))
                 if value is not None and value != []]
        if given:
            return _fail(f"--resume plays the stored tournament as it was set up: drop "
                         f"{', '.join(given)}")
    if args.episodes is None:
        args.episodes = 500
    if args.seed is None:
        args.seed = 0
    if args.resume is not None:
        workers = args.workers if args.workers is not None else 0 if args.ray else None
        result = resume(args.db or Path(DEFAULT_DB), args.resume or None, workers=workers,
                        progress=not args.no_progress, ray=args.ray)
        policies, round_robin, config = result.policies, result.kind == "round_robin", \
            result.config
        return _report(args, result, policies, round_robin, config, args.db or Path(DEFAULT_DB),
                       command_line(args))
    if round_robin and args.policies:
        return _fail("give the policies either as A B or after --round-robin, not both")
    policies = args.round_robin if round_robin else args.policies
    if not round_robin and len(policies) != 2:
        return _fail(f"a match needs two policies, A and B (got {len(policies)}); use "
                     f"--round-robin P1 P2 ... for more")
    env: dict[str, Any] = {} if args.max_steps is None else {"max_steps": args.max_steps}
    if args.team_size is not None:
        env["team_size"] = args.team_size
    if args.task not in (None, "dribble"):
        env["task"] = args.task
    workers = args.workers if args.workers is not None else 0 if args.ray else default_workers()
    config = TournamentConfig(episodes=args.episodes, seed=args.seed, workers=workers,
                              env=env, progress=not args.no_progress, ray=args.ray)
    command = command_line(args)
    meta = {"command": command, "machine": machine_info()}  # with the episodes, for replays
    db_path = None if args.no_db else args.db or Path(DEFAULT_DB)
    if args.league is not None:
        if db_path is None:
            return _fail("--league imports the episodes from the episode database: drop --no-db")
        if args.team_size not in (None, 1):
            return _fail("--league rates players 1v1: drop --league, or --team-size")
        if args.task not in (None, "dribble"):
            return _fail("--league rates dribblers: drop --league, or --task")
        if args.league.exists():  # a registry that is there must open (a new one is made later)
            from league.registry import Registry

            Registry(args.league, create=False).close()
    # run() checks the settings, the policies and the environment before it opens the database
    result = run(policies, config, round_robin=round_robin, db=db_path, meta=meta)
    return _report(args, result, policies, round_robin, config, db_path, command)


def _report(args: argparse.Namespace, result: Any, policies: list[str], round_robin: bool,
            config: Any, db_path: Path | None, command: str) -> int:
    """Print a tournament's result, import it into ``--league`` and write ``--json``."""
    from league.db import EpisodeDB
    from league.stats import format_crosstable, format_match

    actors = f"{config.workers} actor(s)" if config.workers else "one actor per CPU"
    where = f"on Ray ({config.ray}) with {actors}" if config.ray else \
        f"with {counted(config.workers, 'worker')}"
    print(f"{result.kind.replace('_', ' ')}: {counted(len(result.results), 'episode')} in "
          f"{result.wall_seconds:.1f} s {where}, seed {config.seed}")
    for (a, b), stats in result.pairs.items():
        print(f"\n{a} (A) against {b} (B):")
        print(format_match(stats))
    if round_robin:
        print("\n" + format_crosstable(policies, result.pairs))
    if db_path is not None and result.tournament_id is not None:
        with EpisodeDB(db_path) as db:
            ids = db.episode_id_range(result.tournament_id)
        if ids is not None:
            print(f"\nepisodes stored in {db_path} as tournament {result.tournament_id}, "
                  f"episode ids {ids[0]}-{ids[1]}; replay one with: soccer-marl replay --db "
                  f"{db_path} --episode ID")
    if args.league is not None and result.tournament_id is not None:
        from league.league_cli import report
        from league.registry import Registry
        from league.tournament_import import import_tournament

        with Registry(args.league) as registry:
            summary = import_tournament(registry, db_path, [result.tournament_id],
                                        add_missing=True)
        print(report(summary, args.league) + "; see: soccer-marl league table --league "
              f"{args.league}")
    if args.json:
        from soccer_marl.files import write_json_atomic

        write_json_atomic(args.json, record(result, command))
        print(f"wrote {args.json}")
    return 0


def record(result: Any, command: str) -> dict[str, Any]:
    """A tournament's JSON record: its figures, the command and the machine."""
    from soccer_marl.bench import common

    return {**result.to_dict(), "command": command, "machine": common.machine_info()}


def _watch(args: argparse.Namespace) -> int:
    """Until the episodes end (and the hold), or Ctrl-C / SIGTERM: the command line's
    "interrupted", the viewer closed; a viewer that cannot start is an OSError."""
    from league.watch import watch

    watch(args.a, args.b, task=args.task or "dribble", team_size=args.team_size,
          seed=args.seed, episodes=args.episodes, max_steps=args.max_steps, speed=args.speed,
          host=args.host, port=args.port, hold=args.hold)
    return 0


def _replay_web(args: argparse.Namespace) -> int:
    from league.replay import replay_web

    try:
        r = replay_web(args.db or DEFAULT_DB, args.episode, host=args.host, port=args.port,
                       speed=args.speed, hold=args.hold)
    except KeyError as exc:  # no such episode
        return _fail(str(exc).strip("'\""))
    return 0 if r.matches and r.streamed_matches is not False else 1


def _replay(args: argparse.Namespace) -> int:
    from league.replay import describe, replay

    if args.web:
        if args.video is not None:
            return _fail("--web and --video: one at a time")
        return _replay_web(args)
    try:
        r = replay(args.db or DEFAULT_DB, args.episode, args.video, args.fps, args.width,
                   args.height, progress=not args.no_progress)
    except KeyError as exc:  # no such episode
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


def _web_options(parser: argparse.ArgumentParser) -> None:
    """The viewer's options, shared by ``watch`` and ``replay --web``."""
    from soccer_marl.arguments import non_negative_float, port_number
    from soccer_marl.web.studio import DEFAULT_PORT

    parser.add_argument("--port", type=port_number, default=DEFAULT_PORT,
                        help=f"the viewer's port, refused when in use (default: {DEFAULT_PORT})")
    parser.add_argument("--host", default="127.0.0.1",
                        help="127.0.0.1 (the default: this machine only) or 0.0.0.0 / :: "
                             "(every interface: open to the network, without authentication)")
    parser.add_argument("--speed", type=non_negative_float, default=1.0,
                        help="times real time (default: 1; 0: as fast as it plays)")
    parser.add_argument("--hold", type=non_negative_float,
                        help="seconds to keep the last state on view after the end (default: "
                             "until interrupted)")


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``tournament``, ``replay``, ``watch`` and ``league`` to the top-level parser."""
    from league import league_cli
    from league.episodes import TASKS
    from league.tournament import default_workers
    from soccer_marl.arguments import non_negative_int, output_file, positive_float, positive_int
    from soccer_marl.video import SUFFIXES

    t = sub.add_parser("tournament", help="head-to-head dribble episodes (or games) between "
                                          "policies: the paper's metric M, Table 5, an episode "
                                          "database")
    t.add_argument("policies", nargs="*", metavar="POLICY", help=f"A and B; {POLICY_HELP}")
    t.add_argument("--round-robin", nargs="+", metavar="POLICY",
                   help="play every pair of these policies and print a crosstable of M")
    t.add_argument("--episodes", type=positive_int,
                   help="episodes per pair, even: each spawn is played with sides swapped "
                        "(default: 500)")
    t.add_argument("--workers", type=positive_int,
                   help=f"processes (default: one per core, here {default_workers()}); with "
                        f"--ray: Ray actors (default: one per CPU of the cluster)")
    t.add_argument("--ray", metavar="auto|ADDRESS",
                   help="play the episodes on Ray: auto (the cluster Ray finds, else a new one "
                        "on this machine) or a cluster's address; needs the ray extra (pip "
                        "install -e '.[ray]'); the results are those of the local processes")
    t.add_argument("--seed", type=non_negative_int,
                   help="tournament seed: every episode's seed follows from it (default: 0)")
    t.add_argument("--task", choices=TASKS,
                   help="the task played: the dribble (the default) or the game, with goals "
                        "(goals for and against, the goal difference per episode)")
    t.add_argument("--max-steps", type=positive_int,
                   help="policy steps per episode (default: the task's config: 3000 for the "
                        "dribble, 600 for the game)")
    t.add_argument("--team-size", type=positive_int,
                   help="players per team (default: 1): A and B are then lineups, one policy "
                        "for every player or one per player separated by commas, e.g. "
                        "scripted,ppo-dribble")
    t.add_argument("--db", type=_database(False),
                   help=f"SQLite episode database, created when missing (default: {DEFAULT_DB})")
    t.add_argument("--no-db", action="store_true", help="do not store the episodes")
    t.add_argument("--json", type=output_file(), help="write the results to this JSON file")
    t.add_argument("--league", type=league_cli.registry_path(False),
                   help="also record the episodes as matches in this league registry (made "
                        "when missing; policies not in it are added) and update its ratings")
    t.add_argument("--resume", nargs="?", const=0, type=positive_int, metavar="ID",
                   help="continue the interrupted tournament ID of --db (default: the latest "
                        "interrupted one), playing only its missing episodes")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    t.set_defaults(func=_tournament)

    r = sub.add_parser("replay", help="replay a stored tournament episode (and record it)")
    r.add_argument("--db", type=_database(True),
                   help=f"SQLite episode database, written by soccer-marl tournament (default: "
                        f"{DEFAULT_DB})")
    r.add_argument("--episode", type=positive_int, required=True,
                   help="the episode's database id (soccer-marl tournament prints the range)")
    r.add_argument("--video", type=output_file(*SUFFIXES),
                   help="also write the episode to this .mp4 or .gif")
    r.add_argument("--fps", type=positive_float, default=25.0,
                   help="video frames per simulated second")
    r.add_argument("--width", type=positive_int, default=640, help="video width in pixels")
    r.add_argument("--height", type=positive_int, default=480, help="video height in pixels")
    r.add_argument("--web", action="store_true",
                   help="replay it in the browser instead (MuJoCo Studio's web viewer, the "
                        "timeline scrubbing back over the episode), until interrupted")
    _web_options(r)
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=_replay)

    w = sub.add_parser("watch", help="live matches between two policies (or teams) in the "
                                     "browser: MuJoCo Studio's web viewer with an overlay")
    w.add_argument("a", metavar="A", help=f"blue in the first episode; {POLICY_HELP}")
    w.add_argument("b", metavar="B", help="red in the first episode (sides swap every other "
                                          "episode)")
    w.add_argument("--task", choices=TASKS,
                   help="the task played: the dribble (the default) or the game, with goals")
    w.add_argument("--team-size", type=positive_int, default=1,
                   help="players per team (default: 1): A and B are then lineups, as in "
                        "soccer-marl tournament")
    w.add_argument("--seed", type=non_negative_int, default=0,
                   help="the first episode's seed, the next ones' counting up (default: 0)")
    w.add_argument("--episodes", type=positive_int, default=1, help="episodes (default: 1)")
    w.add_argument("--max-steps", type=positive_int,
                   help="policy steps per episode (default: the task's config)")
    _web_options(w)
    w.set_defaults(func=_watch)

    league_cli.register(sub)
