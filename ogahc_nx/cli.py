"""The ``ogahc-nx`` command line.

Each subcommand lives in a module of :mod:`ogahc_nx.commands` that defines
``add_parser(subparsers)``; the parser it returns sets ``func(args) -> int``.

Exit codes and messages:

* a user error (:class:`ogahc_nx.InputError`: a bad input file, a bad state file, bad
  arguments; an input or output path that does not exist, is of the wrong kind or may
  not be used; a missing optional extra) ends with exit code 2 and one line on stderr
  (a :class:`~ogahc_nx.errors.ParameterError` names the arguments it speaks of by the
  options that set them, from its ``parameters``: :func:`cli_message`);
  ``--traceback`` shows its traceback as well;
* anything else is a bug: its traceback and one line asking to report it, exit code 1;
* Ctrl-C ends with exit code 130; a closed pipe (``ogahc-nx demo | head``) quietly.
"""
import argparse
import importlib
import sys
import traceback

from . import __version__
from ._engine import compile_notice
from .errors import InputError, ParameterError

#: Subcommand name -> module under ogahc_nx.commands.
COMMANDS = {
    "demo": "demo",
    "analyse": "analyse",
    "experiment": "experiment",
}

#: Errors of the operating system about a path the user gave: user errors.
PATH_ERRORS = (FileNotFoundError, FileExistsError, IsADirectoryError, NotADirectoryError,
               PermissionError)

#: How the message of an ImportError about a missing optional extra names the extra.
EXTRA_HINT = "pip install 'ogahc_nx["


class ArgumentParser(argparse.ArgumentParser):
    """An argument parser that reports bad arguments in one line on stderr (exit code 2).

    Examples
    --------
    >>> from ogahc_nx.cli import ArgumentParser
    >>> parser = ArgumentParser(prog="tool")
    >>> _ = parser.add_argument("--n", type=int)
    >>> try:
    ...     parser.parse_args(["--n", "x"])
    ... except SystemExit as exit:
    ...     print(exit.code)
    2
    """

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_known_args(self, args=None, namespace=None):
        # argparse takes "-inf" or "-1e-3" for an option: attach such a value to the
        # option before it ("--psi -inf" -> "--psi=-inf").
        args = list(sys.argv[1:] if args is None else args)
        joined = []
        for arg in args:
            if (joined and _is_negative_number(arg) and joined[-1].startswith("--")
                    and "=" not in joined[-1]):
                joined[-1] = f"{joined[-1]}={arg}"
            else:
                joined.append(arg)
        return super().parse_known_args(joined, namespace)


def _is_negative_number(text):
    if not text.startswith("-"):
        return False
    try:
        float(text)
    except ValueError:
        return False
    return True


def option_names(parser):
    """``{parameter name: option}`` of a parser's options (``next_state`` -> ``--next-state``)."""
    names = {}
    for action in parser._actions:
        long = [o for o in action.option_strings if o.startswith("--")]
        if long and action.dest:
            names[action.dest] = long[0]
    return names


def cli_message(err, names):
    """The message of ``err`` in the words of the command line.

    A :class:`~ogahc_nx.errors.ParameterError` carries the names of the arguments it
    speaks of (``err.parameters``); each that an option sets is named by that option,
    from ``names`` (``{parameter: option}``, see :func:`option_names`). Any other message
    is shown as it is: file names, column names and values are never rewritten.

    Examples
    --------
    >>> from ogahc_nx.cli import cli_message
    >>> from ogahc_nx.errors import ParameterError, TransitionFileError
    >>> names = {"rho": "--rho", "next_state": "--next-state", "format": "--format"}
    >>> cli_message(ParameterError("rho must be a finite number >= 0, got -1.0", "rho"), names)
    '--rho must be a finite number >= 0, got -1.0'
    >>> cli_message(ParameterError("pass {format=} one of ('csv', 'tsv')", "format"), names)
    "pass --format one of ('csv', 'tsv')"
    >>> cli_message(TransitionFileError("next_state.csv", "empty value", column="next_state"), names)
    "next_state.csv, column 'next_state': empty value"
    """
    if isinstance(err, ParameterError):
        return err.worded(names)
    inner = getattr(err, "parameter_error", None)  # a file error about an option's value
    if isinstance(inner, ParameterError):
        return str(err).replace(str(inner), inner.worded(names))
    return str(err)


def build_parser():
    """The parser of ``ogahc-nx`` with every subcommand of :data:`COMMANDS`.

    A subcommand module that cannot be imported is an error (the installation is broken),
    never skipped.

    Examples
    --------
    >>> from ogahc_nx.cli import build_parser
    >>> args = build_parser().parse_args(["--traceback", "demo", "--no-plot"])
    >>> args.command, args.traceback, args.no_plot
    ('demo', True, True)
    """
    parser = ArgumentParser(
        prog="ogahc-nx",
        description="Skills and bottlenecks in RL state-transition graphs (OGAHC).",
    )
    parser.add_argument("--version", action="version", version=f"ogahc_nx {__version__}")
    parser.add_argument("--traceback", action="store_true",
                        help="show the traceback of user errors too (bugs always show it)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    for module in COMMANDS.values():
        importlib.import_module(f"ogahc_nx.commands.{module}").add_parser(sub)
    return parser


def is_user_error(err):
    """Whether ``err`` is the user's to fix (one line, exit 2) rather than a bug.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.cli import is_user_error
    >>> is_user_error(ox.TransitionFileError("log.csv", "missing value"))
    True
    >>> is_user_error(ImportError("reading Parquet files needs pyarrow: pip install 'ogahc_nx[io]'"))
    True
    >>> is_user_error(ValueError("an error inside the library"))
    False
    """
    if isinstance(err, (InputError,) + PATH_ERRORS):
        return True
    return isinstance(err, ImportError) and EXTRA_HINT in str(err)


def main(argv=None):
    """Run ``ogahc-nx`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    Examples
    --------
    >>> from ogahc_nx.cli import main
    >>> main(["analyse", "missing.csv", "--out", "results"])
    2
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with compile_notice(lambda line: print(f"ogahc-nx: {line}", file=sys.stderr, flush=True)):
            return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("ogahc-nx: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `ogahc-nx demo | head`
        sys.stderr.close()
        return 0
    except Exception as err:
        if not is_user_error(err):
            traceback.print_exc()
            print(f"ogahc-nx {args.command}: internal error ({type(err).__name__}): this is a "
                  f"bug in ogahc_nx {__version__}; please report it with the traceback above",
                  file=sys.stderr)
            return 1
        if args.traceback:
            traceback.print_exc()
        message = cli_message(err, option_names(_command_parser(parser, args)))
        from .analysis.summary import console_text

        line = console_text(f"ogahc-nx {args.command}: error: {message}").replace("\n", "\\n")
        print(line, file=sys.stderr)
        return 2


def _command_parser(parser, args):
    """The (sub)parser whose options ``args`` was parsed with (``experiment NAME``'s own)."""
    while True:
        sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
        name = None if sub is None else getattr(args, sub.dest, None)
        if name not in getattr(sub, "choices", {}):
            return parser
        parser = sub.choices[name]


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
