"""The ``ogahc-nx`` command line.

Each subcommand lives in a module of :mod:`ogahc_nx.commands` that defines
``add_parser(subparsers)``; the parser it returns sets ``func(args) -> int``.
User errors (bad arguments, bad input files) end with exit code 2 and one line on
stderr, never a traceback.
"""
import argparse
import importlib
import sys

from . import __version__

#: Subcommand name -> module under ogahc_nx.commands.
COMMANDS = {
    "demo": "demo",
    "analyse": "analyse",
    "experiment": "experiment",
}


class UserError(Exception):
    """An error caused by the user's arguments or input (exit code 2, no traceback)."""


class ArgumentParser(argparse.ArgumentParser):
    """An argument parser that reports bad arguments in one line on stderr (exit code 2)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser():
    parser = ArgumentParser(
        prog="ogahc-nx",
        description="Skills and bottlenecks in RL state-transition graphs (OGAHC).",
    )
    parser.add_argument("--version", action="version", version=f"ogahc_nx {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    for name, module in COMMANDS.items():
        try:
            mod = importlib.import_module(f"ogahc_nx.commands.{module}")
        except ModuleNotFoundError as err:
            if err.name != f"ogahc_nx.commands.{module}":
                raise
            continue
        mod.add_parser(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("ogahc-nx: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `ogahc-nx demo | head`
        sys.stderr.close()
        return 0
    except (UserError, ValueError, TypeError, FileNotFoundError, IsADirectoryError,
            PermissionError, ImportError) as err:
        # ImportError: a missing optional extra; its message names the extra.
        print(f"ogahc-nx {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
