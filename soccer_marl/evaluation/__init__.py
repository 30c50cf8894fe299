"""Evaluations of policies against the paper's baselines: ``soccer-marl eval racing``."""

from __future__ import annotations

import argparse

from soccer_marl.evaluation import racing


def register(sub: argparse._SubParsersAction) -> None:
    """The ``eval`` command and its subcommands."""
    parser = sub.add_parser("eval", help="evaluate a policy against the paper's baseline")
    esub = parser.add_subparsers(dest="evaluation", required=True, metavar="EVALUATION")
    racing.add_parser(esub)


__all__ = ["racing", "register"]
