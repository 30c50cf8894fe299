"""What every command of the command line shares, below the commands themselves: argument
types that check numbers and output paths before any work (``type=`` functions, each error one
line naming the option), the parser class (defaults shown, a usage error in one line with a
"did you mean" for a mistyped option) and the command as given, for results' records.

Commands import from here; :mod:`soccer_marl.cli` imports the commands, so that the layers
point one way.
"""

from __future__ import annotations

import argparse
import difflib
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

from soccer_marl.files import check_output_dir, check_output_file


# -- argument checks (argparse ``type=`` functions) -------------------------------------------
def _number(text: str, kind: type, low: float, inclusive: bool) -> int | float:
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected {'an integer' if kind is int else 'a number'}, got {text!r}") from None
    if kind is float and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if value < low or (value == low and not inclusive):
        bound = f"at least {low:g}" if inclusive else f"greater than {low:g}"
        raise argparse.ArgumentTypeError(f"must be {bound}, got {text}")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1."""
    return int(_number(text, int, 1, True))


def non_negative_int(text: str) -> int:
    """An integer >= 0."""
    return int(_number(text, int, 0, True))


def positive_float(text: str) -> float:
    """A finite number > 0."""
    return float(_number(text, float, 0.0, False))


def non_negative_float(text: str) -> float:
    """A finite number >= 0."""
    return float(_number(text, float, 0.0, True))


def port_number(text: str) -> int:
    """A TCP port, 1..65535."""
    port = int(_number(text, int, 1, True))
    if port > 65535:
        raise argparse.ArgumentTypeError(f"a port is at most 65535, got {text}")
    return port


def path_type(check: Callable[[str], Path], name: str) -> Callable[[str], Path]:
    def parse(text: str) -> Path:
        try:
            return check(text)
        except (ValueError, OSError) as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = name
    return parse


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """A path where a file (ending in one of ``suffixes``, when given) can be written."""
    return path_type(lambda text: check_output_file(text, suffixes), "output file")


#: A folder that exists or can be made, and written to.
output_dir = path_type(check_output_dir, "output folder")


# -- the parser ---------------------------------------------------------------------------------
class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows every option's default, except the unset (None) and off (flags) ones."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if (action.default is None or action.default is False
                or action.default == argparse.SUPPRESS or "default" in text):
            return text
        return super()._get_help_string(action)


class _Subcommands(argparse._SubParsersAction):
    """Subcommands whose own ``--help`` starts with the line the command list shows."""

    def add_parser(self, name: str, **kwargs: object) -> argparse.ArgumentParser:
        kwargs.setdefault("description", kwargs.get("help"))
        return super().add_parser(name, **kwargs)


class Parser(argparse.ArgumentParser):
    """An argument parser that shows defaults and reports a usage error in one line."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self.register("action", "parsers", _Subcommands)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                   namespace: argparse.Namespace | None = None) -> argparse.Namespace:
        """As argparse's, with a "did you mean" for a mistyped option, from the options of
        the (sub)command it was given to."""
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            chosen = self._chosen(parsed)
            hints = []
            for extra in extras:
                if extra.startswith("-"):
                    close = difflib.get_close_matches(extra.split("=", 1)[0],
                                                      list(chosen._option_string_actions), n=1)
                    hints += [f"did you mean {close[0]} for {extra}?"] if close else []
            chosen.error(" ".join(["unrecognized arguments:", *extras]) +
                         ("; " + "; ".join(hints) if hints else ""))
        return parsed

    def _chosen(self, parsed: argparse.Namespace) -> argparse.ArgumentParser:
        """The innermost (sub)command parser that ``parsed`` went through."""
        parser: argparse.ArgumentParser = self
        while True:
            subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
            name = getattr(parsed, subs[0].dest, None) if subs else None
            if name is None or name not in subs[0].choices:
                return parser
            parser = subs[0].choices[name]


def command_line(args: argparse.Namespace) -> str:
    """The command as it was given, for the results' records."""
    return " ".join(["soccer-marl", *getattr(args, "argv", sys.argv[1:])])
