"""One command-line grammar: an option name means one thing in every command that has it."""

from __future__ import annotations

import argparse
import re
from collections import defaultdict

from soccer_marl.cli import build_parser

#: What each option that two or more commands share means: its help, in every command, says so.
MEANINGS = {
    "--config": r"YAML, a path or relative to configs/",
    "--db": r"episode database",
    "--episodes": r"episodes",
    "--fps": r"frames per simulated second",
    "--generations": r"CMA-ES generations",
    "--kicks": r"^kicks",
    "--height": r"height in pixels",
    "--hold": r"^seconds to keep",
    "--host": r"127\.0\.0\.1",
    "--json": r"write the results to this JSON file",
    "--league": r"league registry",
    "--matches": r"latest matches",
    "--max-steps": r"^policy steps per episode",
    "--no-progress": r"^no progress",
    "--opponent": r"opponent",
    "--out": r"\b(file|folder|figure)\b",
    "--params": r"walk parameters",
    "--port": r"\bport\b",
    "--popsize": r"candidates per generation",
    "--ray": r"needs the ray extra",
    "--repeats": r"repeats",
    "--resume": r"^continue",
    "--seconds": r"simulated seconds",
    "--seed": r"seed",
    "--sigma": r"initial step",
    "--speed": r"times real time",
    "--start": r"YAML to start from",
    "--steps": r"policy steps",
    "--task": r"^the task played",
    "--team-size": r"^players per team",
    "--width": r"width in pixels",
    "--workers": r"^processes|^environment processes",
}


def _options() -> dict[str, list[tuple[str, argparse.Action]]]:
    """Every option string of every (sub)command: {option: [(command, action), ...]}."""
    found: dict[str, list[tuple[str, argparse.Action]]] = defaultdict(list)

    def walk(parser: argparse.ArgumentParser, command: str) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{command} {name}")
            for option in action.option_strings:
                if option not in ("-h", "--help"):
                    found[option].append((command, action))

    walk(build_parser(), "soccer-marl")
    return found


def test_every_shared_option_has_one_meaning():
    options = _options()
    shared = {o for o, uses in options.items() if len(uses) > 1}
    unstated = shared - set(MEANINGS)
    assert not unstated, f"options shared without a stated meaning: {unstated}"
    for option in sorted(shared):
        for command, action in options[option]:
            assert re.search(MEANINGS[option], action.help or "", re.IGNORECASE), (
                f"{command} {option}: {action.help!r} does not mean {MEANINGS[option]!r}")


def test_no_command_has_two_names_for_one_option():
    for uses in _options().values():
        for command, action in uses:
            longs = [o for o in action.option_strings if o.startswith("--")]
            assert len(longs) == 1, f"{command}: {longs} name one option"


def test_the_same_kind_of_value_everywhere():
    """An option takes the same kind of value (or none) in every command: a flag is a flag."""
    for option, uses in _options().items():
        kinds = {(type(a).__name__, a.nargs not in (None, 0)) for _, a in uses
                 if not isinstance(a, argparse._HelpAction)}
        flags = {k for k in kinds if k[0] in ("_StoreTrueAction", "_StoreFalseAction")}
        assert not flags or flags == kinds, f"{option} is a flag in some commands only: {kinds}"
