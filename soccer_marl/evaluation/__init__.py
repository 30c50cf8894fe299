"""Evaluations of policies against the paper's baselines: ``soccer-marl eval racing`` and
``soccer-marl eval dribble``; ``soccer-marl eval suite`` (``league.suite``) plays a dribbler
against a suite of opponents."""

from __future__ import annotations

import argparse

from soccer_marl.evaluation import dribble, racing


def register(sub: argparse._SubParsersAction) -> None:
    """The ``eval`` command and its subcommands."""
    parser = sub.add_parser("eval", help="evaluate a policy against the paper's baseline")
    esub = parser.add_subparsers(dest="evaluation", required=True, metavar="EVALUATION")
    racing.add_parser(esub)
    dribble.add_parser(esub)
    from league import suite  # the suite plays tournaments: the league layer's

    suite.add_parser(esub)


__all__ = ["dribble", "racing", "register"]
