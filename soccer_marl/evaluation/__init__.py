"""Evaluations of policies against the paper's baselines: ``soccer-marl eval racing`` and
``soccer-marl eval dribble``; ``soccer-marl eval suite`` (``league.suite``) plays a dribbler
against a suite of opponents."""

from __future__ import annotations

import argparse

from soccer_marl.evaluation import dribble, racing


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """The ``eval`` command and its subcommands; the subcommands' parsers, for the layers
    above to add theirs (``eval suite``: :mod:`league.suite`)."""
    parser = sub.add_parser("eval", help="evaluate a policy against the paper's baseline")
    esub = parser.add_subparsers(dest="evaluation", required=True, metavar="EVALUATION")
    racing.add_parser(esub)
    dribble.add_parser(esub)
    return esub


__all__ = ["dribble", "racing", "register"]
