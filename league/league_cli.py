"""``soccer-marl league ...``: the registry's commands (registered by ``league.cli``).

``init`` (a registry with the permanent members), ``add`` (a member), ``import-tournament``
(an episode database's tournaments as matches), ``table`` (members ranked by rating),
``opponents`` (the learner's PFSP probabilities), ``plot`` (ratings and payoff figure),
``rerate`` (every match rated again), ``report`` and ``serve`` (the league page,
:mod:`league.report`, :mod:`league.serve`) and ``train`` (a PPO learner against the league,
:mod:`league.trainer`). A user error raises ValueError or OSError, which
``soccer_marl.cli.main`` reports as one line with exit status 2.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from league.config import DEFAULT_CONFIG
from league.registry import DEFAULT_REGISTRY


def registry_path(must_exist: bool) -> Callable[[str], Path]:
    """An argparse type: a path that can hold (``must_exist``: holds) a league registry."""
    from league.registry import check_registry_path
    from soccer_marl.arguments import path_type

    return path_type(lambda text: check_registry_path(text, must_exist), "league registry")


def _episode_db(text: str) -> Path:
    """An argparse type: an existing tournament episode database."""
    from league.db import check_database_path
    from soccer_marl.arguments import path_type

    return path_type(lambda t: check_database_path(t, must_exist=True), "episode database")(text)


def _config(text: str) -> Any:
    """An argparse type: a league configuration file, read and checked."""
    from league.config import load_league_config

    try:
        return load_league_config(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(" ".join(str(exc).split())) from None


def _mapping(text: str) -> tuple[str, str]:
    spec, sep, name = text.rpartition("=")
    if not sep or not spec or not name:
        raise argparse.ArgumentTypeError(f"expected SPEC=NAME, got {text!r}")
    return spec, name


def _open(args: argparse.Namespace, create: bool = False) -> Any:
    from league.registry import Registry

    ratings = args.config.ratings if create else None
    return Registry(args.registry, create=create, ratings=ratings)


def _payoff(registry: Any, config: Any) -> Any:
    from league.payoff import PayoffTable

    table = PayoffTable(config.payoff)
    table.add_matches(registry.matches())
    return table


# -- commands -------------------------------------------------------------------------------
def _init(args: argparse.Namespace) -> int:
    from policies import make_policy

    for spec in args.config.permanent:
        make_policy(spec, task="dribble")  # a bad spec fails before the registry is touched
    with _open(args, create=True) as registry:
        for spec in args.config.permanent:
            registry.add_member(spec, spec, kind="permanent", exist_ok=True)
        names = [m.name for m in registry.members()]
    print(f"league registry {args.registry}: {len(names)} members ({', '.join(names)})")
    return 0


def _add(args: argparse.Namespace) -> int:
    from policies import make_policy

    make_policy(args.policy, task="dribble")  # the policy must load and play the dribble
    with _open(args, create=True) as registry:
        kind = None if args.kind == "auto" else args.kind
        m = registry.add_member(args.name, args.policy, parent=args.parent, steps=args.steps,
                                kind=kind)
    sha = f", sha256 {m.sha256[:12]}" if m.sha256 else ""
    parent = f", parent {m.parent}" if m.parent else ""
    print(f"added member {m.name} ({m.kind}, policy {m.policy}{sha}{parent}, {m.steps} steps) "
          f"to {args.registry}")
    return 0


def _import(args: argparse.Namespace) -> int:
    from league.tournament_import import import_tournament

    with _open(args, create=True) as registry:
        summary = import_tournament(registry, args.episodes, args.tournament,
                                    names=dict(args.as_), add_missing=args.add_missing)
    print(report(summary, args.registry))
    return 0


def report(summary: Any, db: Any) -> str:
    """One line on an import (``league.tournament_import.ImportSummary``)."""
    added = (f"; added members {', '.join(summary.members_added)}"
             if summary.members_added else "")
    skipped = (f"; left out the tournament(s) of teams {', '.join(map(str, summary.teams_skipped))}"
               if summary.teams_skipped else "")
    return (f"imported tournament(s) {', '.join(map(str, summary.tournaments)) or 'none'} into "
            f"{db}: {summary.added} new matches, {summary.present} already there{added}"
            f"{skipped}")


def format_table(members: Any, ratings: Any, records: Any, z: float,
                 nash: Any = None, suites: Any = None) -> str:
    """Members ranked by their conservative rating mu - z sigma; with ``nash``
    (``league.nash.NashAveraging``) each one's weight in the Nash mixture and score against it;
    with ``suites`` (``Registry.suites()``, when any member has played one) each one's worst
    dribble rate on the opponent suite."""
    from league.stats import format_grid
    from league.table import table_rows

    return format_grid(table_rows(members, ratings, records, z, nash, suites))


def _table(args: argparse.Namespace) -> int:
    with _open(args) as registry:
        members, matches, ratings = registry.snapshot()
        records, config, suites = registry.records(), registry.rating_config, registry.suites()
    if not members:
        print(f"no members in {args.registry} yet; add some with: soccer-marl league init --league "
              f"{args.registry}")
        return 0
    from league.nash import empirical_win_probs, exploitability, nash_averaging

    names = [m.name for m in members]
    win_probs = empirical_win_probs(names, matches)
    nash = nash_averaging(names, win_probs)
    print(format_table(members, ratings, records, config.z, nash, suites))
    for e in exploitability(members, win_probs):
        print(f"exploitability of main agent {e.main}: {e.win_rate:.1%}, the best exploiter's "
              f"win rate against it over their decisive matches ({e.exploiter})")
    print(f"{len(members)} members, {len(matches)} matches; ratings: openskill "
          f"{config.model}, draws {'left out' if config.draws == 'exclude' else 'as ties'}; "
          f"Nash averaging over each pair's decisive matches (a pair without one counts as "
          f"even): the maximum-entropy Nash mixture and each member's expected margin against "
          f"it")
    return 0


def _opponents(args: argparse.Namespace) -> int:
    import numpy as np

    from league import matchmaking
    from league.stats import format_grid

    config = args.config
    with _open(args) as registry:
        registry.member(args.learner)  # unknown: one line naming the closest
        members = registry.members()
        payoff = _payoff(registry, config)
    mm = config.matchmaking
    probs = matchmaking.probabilities(args.learner, members, payoff.win_prob, mm)
    kinds = {m.name: m.kind for m in members}
    rows = [["opponent", "kind", "games", "x (learner wins)", f"f_{mm.weighting}(x)",
             "probability"]]
    for name, p in probs.items():
        if name == args.learner:
            rows.append([f"{name} (latest self)", kinds[name], "-", "-", "-", f"{p:.4f}"])
            continue
        x = payoff.win_prob(args.learner, name)
        rows.append([name, kinds[name], str(payoff.games(args.learner, name)), f"{x:.3f}",
                     f"{float(matchmaking.weights([x], mm)[0]):.4f}", f"{p:.4f}"])
    print(format_grid(rows))
    if args.draw:
        drawn = matchmaking.draw(probs, np.random.default_rng(args.seed), args.draw)
        counts = {name: drawn.count(name) for name in probs}
        print(f"{args.draw} draws (seed {args.seed}): "
              + ", ".join(f"{name} {n}" for name, n in counts.items()))
    return 0


def _plot(args: argparse.Namespace) -> int:
    from league.nash import empirical_win_probs, nash_averaging
    from league.plots import plot_league

    with _open(args) as registry:
        members, matches, ratings = registry.snapshot()
        payoff = _payoff(registry, args.config)
        z = registry.rating_config.z
    names = [m.name for m in members]
    nash = nash_averaging(names, empirical_win_probs(names, matches)) if names else None
    out = plot_league(members, ratings, payoff, args.out, z, nash)
    print(f"wrote {out}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from league.report import write_report

    report = write_report(args.registry, args.config, args.out, args.db, args.matches)
    figures = report.files[1:]
    print(f"wrote {report.index}" + (f" and {', '.join(figures)}" if figures else ""))
    return 0


def _serve(args: argparse.Namespace) -> int:
    from league.serve import serve

    serve(args.registry, args.config, args.db, args.host, args.port, args.viewer_port,
          args.matches)
    return 0


def _rerate(args: argparse.Namespace) -> int:
    from league.registry import Registry

    with Registry(args.registry, create=False) as registry:
        ratings = registry.rerate(args.config.ratings)
        count = registry.match_count()
    print(f"rated {count} matches again for {len(ratings)} members in {args.registry}")
    return 0


def _train(args: argparse.Namespace) -> int:
    from league.train_config import plan_league_run
    from league.trainer import train_league
    from soccer_marl.arguments import command_line

    train = {key: value for key, value in (("seed", args.seed), ("workers", args.workers),
                                           ("total_steps", args.steps)) if value is not None}
    config, run_dir, resume = plan_league_run(args.config, train, args.out, args.resume,
                                              registry=args.registry, name=args.name,
                                              role=args.role)
    train_league(config, run_dir, resume=resume, command=command_line(args),
                 progress=not args.no_progress, await_members=args.await_member or ())
    return 0


def _population(args: argparse.Namespace) -> int:
    from league.population import load_population, plan, run_population

    planned = plan(load_population(args.config))
    results = run_population(planned, ray=args.ray)
    return 0 if all(r.code == 0 for r in results) else 1


# -- the parser -------------------------------------------------------------------------------
def _command(commands: argparse._SubParsersAction, name: str, help: str,
             func: Callable[[argparse.Namespace], int], must_exist: bool,
             config: bool = True) -> argparse.ArgumentParser:
    """A ``league`` subcommand with the options they share: ``--league`` and ``--config``."""
    parser = commands.add_parser(name, help=help)
    parser.add_argument("--league", dest="registry", type=registry_path(must_exist),
                        default=DEFAULT_REGISTRY,
                        help="the league registry (SQLite)"
                             + ("" if must_exist else ", created when missing"))
    if config:
        parser.add_argument("--config", type=_config, default=DEFAULT_CONFIG,
                            help="league settings (YAML, a path or relative to configs/)")
    parser.set_defaults(func=func)
    return parser


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``league`` and its subcommands to the top-level parser."""
    from soccer_marl.arguments import non_negative_int, output_file, positive_int

    commands = sub.add_parser(
        "league", help="the league registry: members, matches, ratings, the payoff table and "
                       "matchmaking").add_subparsers(dest="league_command", required=True,
                                                     metavar="COMMAND")
    _command(commands, "init", "make a registry with the configured permanent members", _init,
             False)
    a = _command(commands, "add", "register a policy as a league member", _add, False)
    a.add_argument("name", help="the member's name, unique in the registry")
    a.add_argument("policy", help="its policy: a registered name (frozen, scripted, ...), "
                                  "'package.module:factory' or a policy file")
    a.add_argument("--parent", help="the member it was trained from")
    a.add_argument("--steps", type=non_negative_int, default=0,
                   help="policy steps of training behind it")
    a.add_argument("--kind", choices=("auto", "permanent", "learned"), default="auto",
                   help="auto: learned for a policy file, permanent otherwise")
    i = _command(commands, "import-tournament", "record a tournament episode database's "
                                                "episodes as matches (and rate them)", _import,
                 False)
    i.add_argument("episodes", type=_episode_db, metavar="EPISODE_DB",
                   help="the episode database soccer-marl tournament wrote")
    i.add_argument("--tournament", type=positive_int, nargs="+",
                   help="the tournament ids to import (default: all)")
    i.add_argument("--as", dest="as_", type=_mapping, action="append", default=[],
                   metavar="SPEC=NAME", help="the member a tournament policy spec stands for "
                                             "(repeatable; default: found by name, spec or file)")
    i.add_argument("--add-missing", action="store_true",
                   help="add a policy no member fits as a member of its own name")
    _command(commands, "table", "the members ranked by conservative rating mu - 3 sigma",
             _table, True, config=False)
    o = _command(commands, "opponents", "the learner's opponents and their PFSP probabilities",
                 _opponents, True)
    o.add_argument("learner", help="the learning member")
    o.add_argument("--draw", type=non_negative_int, default=0,
                   help="also draw this many opponents and count them")
    o.add_argument("--seed", type=non_negative_int, default=0, help="seed of the draws")
    p = _command(commands, "plot", "ratings against training steps and the payoff heat map",
                 _plot, True)
    p.add_argument("--out", type=output_file(".png", ".pdf", ".svg"), required=True,
                   help="the figure (.png, .pdf or .svg)")
    _command(commands, "rerate", "rate every match again, with the config's rating settings",
             _rerate, True)
    _add_page(commands)
    _add_train(commands)


def _add_page(commands: argparse._SubParsersAction) -> None:
    """``league report`` and ``league serve``: the league page."""
    from league.report import MATCH_LIMIT
    from league.serve import DEFAULT_HOST, DEFAULT_PORT, VIEWER_PORT
    from soccer_marl.arguments import output_dir, port_number, positive_int

    r = _command(commands, "report", "the league page: the members, the figures and the latest "
                                     "matches as HTML and PNG files", _report, True)
    s = _command(commands, "serve", "the league page in a browser, each tournament match "
                                    "linked to its replay in the viewer", _serve, True)
    for parser in (r, s):
        parser.add_argument("--db", type=_episode_db,
                            help="the episode database of the tournaments imported: their "
                                 "matches link to their replays")
        parser.add_argument("--matches", type=positive_int, default=MATCH_LIMIT,
                            help="how many of the latest matches the page lists")
    r.add_argument("--out", type=output_dir, required=True,
                   help="the folder for index.html and the figures")
    s.add_argument("--host", default=DEFAULT_HOST,
                   help="the address to listen on (default: 127.0.0.1, this machine only); "
                        "any other opens the page to the network, without authentication")
    s.add_argument("--port", type=port_number, default=DEFAULT_PORT, help="the page's port")
    s.add_argument("--viewer-port", type=port_number, default=VIEWER_PORT,
                   help="the port the replay viewer serves on (with --db)")


def _add_train(commands: argparse._SubParsersAction) -> None:
    from league.matchmaking import ROLES
    from league.train_config import DEFAULT_TRAIN_CONFIG
    from soccer_marl.arguments import non_negative_int, output_dir, positive_int

    t = commands.add_parser("train", help="train a PPO learner against the league: the "
                                          "curriculum's stages, then opponents drawn by "
                                          "matchmaking; snapshots join the league")
    t.add_argument("--config", help=f"league training config (YAML, a path or relative to "
                                    f"configs/; default: {DEFAULT_TRAIN_CONFIG})")
    t.add_argument("--league", dest="registry", type=registry_path(False),
                   help=f"the league registry, made when missing (default: the config's, "
                        f"{DEFAULT_REGISTRY})")
    t.add_argument("--out", type=output_dir,
                   help="run folder (default: runs/league/CONFIG-seedS)")
    t.add_argument("--resume", metavar="DIR",
                   help="continue the run in DIR from its latest checkpoint")
    t.add_argument("--steps", type=positive_int, help="policy steps in all, the budget "
                                                       "(default: the config's)")
    t.add_argument("--seed", type=non_negative_int, help="seed (default: the config's)")
    t.add_argument("--workers", type=non_negative_int,
                   help="environment processes (0: in the trainer's; default: the config's)")
    t.add_argument("--name", help="the learner's member name (default: the config's, else the "
                                  "run folder's name)")
    t.add_argument("--role", choices=ROLES,
                   help="whom the learner plays: main (PFSP and self-play), main_exploiter (the "
                        "main agents' latest selves), league_exploiter (PFSP, no self-play); "
                        "default: the config's, main")
    t.add_argument("--await-member", action="append", metavar="NAME",
                   help="before the first league game, wait (at most 10 minutes) until member "
                        "NAME is in the registry, e.g. the main agent an exploiter starts "
                        "beside; repeatable")
    t.add_argument("--no-progress", action="store_true",
                   help="no progress line per iteration (progress.jsonl has them all)")
    t.set_defaults(func=_train)
    from league.population import DEFAULT_POPULATION

    p = commands.add_parser("population", help="train several learners (main agents, "
                                               "exploiters) at once on one registry, each "
                                               "resuming where its folder has a checkpoint")
    p.add_argument("config", nargs="?", default=DEFAULT_POPULATION,
                   help=f"population config (YAML, a path or relative to configs/; default: "
                        f"{DEFAULT_POPULATION})")
    p.add_argument("--ray", metavar="auto|ADDRESS",
                   help="run each learner as a Ray actor: auto joins or starts a local Ray, "
                        "ADDRESS a cluster's (needs the ray extra); default: a process each "
                        "on this machine")
    p.set_defaults(func=_population)
