"""The ``gesto`` command line: one sub-command module per topic under ``gesto.cli.commands``.

An option's value may be a negative number, or a comma list that starts with one, written as
is: ``--target -0.3,0.2,0.1``, ``--seed -1`` (argparse alone reads ``-0.3,0.2,0.1`` as an
option and fails with "expected one argument"; see ``GestoParser``).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import re
import sys
from collections.abc import Iterable, Sequence

from gesto.cli import commands

_NUMBER = r"(?:(?:\d+(?:\.\d*)?|\.\d+)(?:e[-+]?\d+)?|inf(?:inity)?|nan)"
# A negative number, or a comma list of numbers whose first is negative: "-1", "-0.3,0.2,0.1".
NEGATIVE_VALUE = re.compile(rf"-{_NUMBER}(?:\s*,\s*[-+]?{_NUMBER})*", re.IGNORECASE)


def join_negative_values(argv: Sequence[str], value_options: Iterable[str],
                         options: Iterable[str] = ()) -> list[str]:
    """``argv`` with each option of ``value_options`` that is followed by a negative number
    (or a number list starting with one) joined to it: ``--target -0.3,0.2,0.1`` becomes
    ``--target=-0.3,0.2,0.1``. ``options`` (every option string, flags too) lets an
    unambiguous abbreviation (``--tar``) count as the option it stands for; nothing after
    ``--`` changes."""
    value_options = set(value_options)
    longs = {o for o in {*options, *value_options} if o.startswith("--")}
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token == "--":
            out.extend(argv[i:])
            break
        if (i + 1 < len(argv) and _takes_value(token, value_options, longs)
                and NEGATIVE_VALUE.fullmatch(argv[i + 1])):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


def _takes_value(token: str, value_options: set[str], longs: set[str]) -> bool:
    if token in value_options:
        return True
    if not token.startswith("--") or "=" in token or token in longs:
        return False
    matches = [o for o in longs if o.startswith(token)]
    return len(matches) == 1 and matches[0] in value_options


class GestoParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` (its sub-command parsers are of this class too) that reads a
    negative number or number list after an option that takes a value as that value
    (``join_negative_values``), wherever its ``parse_args`` is called. Which options take a
    value it records as they are added, from the ``Action`` that ``add_argument`` returns."""

    def __init__(self, *args, **kwargs):
        self.value_options: set[str] = set()  # option strings that take a value
        self.flag_options: set[str] = set()  # and those that take none
        self.commands: dict[str, argparse.ArgumentParser] = {}  # sub-command parsers by name
        super().__init__(*args, **kwargs)

    def add_subparsers(self, **kwargs):
        action = super().add_subparsers(**kwargs)
        self.commands = action.choices  # filled as add_parser is called
        return action

    def add_argument(self, *args, **kwargs):
        return self._record(super().add_argument(*args, **kwargs))

    def add_argument_group(self, *args, **kwargs):
        return self._recording(super().add_argument_group(*args, **kwargs))

    def add_mutually_exclusive_group(self, **kwargs):
        return self._recording(super().add_mutually_exclusive_group(**kwargs))

    def _record(self, action: argparse.Action) -> argparse.Action:
        target = self.flag_options if action.nargs == 0 else self.value_options
        target.update(action.option_strings)
        return action

    def _recording(self, group):
        add = group.add_argument

        def add_argument(*args, **kwargs):
            return self._record(add(*args, **kwargs))

        group.add_argument = add_argument
        return group

    def parse_known_args(self, args=None, namespace=None):
        argv = sys.argv[1:] if args is None else list(args)
        argv = join_negative_values(argv, self.value_options, self.flag_options)
        return super().parse_known_args(argv, namespace)


def build_parser() -> argparse.ArgumentParser:
    parser = GestoParser(
        prog="gesto",
        description="Human-like, style-conditioned robot arm movements.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(subparsers)
    for command in subparsers.choices.values():  # accepted after the command as well as before
        _robots_dir_option(command, default=argparse.SUPPRESS)
    _robots_dir_option(parser, default=None)
    return parser


def _robots_dir_option(parser: argparse.ArgumentParser, default) -> None:
    parser.add_argument("--robots-dir", metavar="DIR", default=default,
                        help="a folder of robot spec files loaded beside the shipped ones "
                             "(default: $GESTO_ROBOTS_DIR)")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.robots_dir is not None:
        from gesto.robots import ROBOTS_DIR_ENV

        # The environment, so that the service's worker processes see it too.
        os.environ[ROBOTS_DIR_ENV] = os.path.abspath(args.robots_dir)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130
    except Exception as error:  # domain errors carry a message meant for the user
        from gesto.service.errors import user_facing

        message = user_facing(error)
        if message is None:
            raise
        print(f"gesto {args.command}: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
