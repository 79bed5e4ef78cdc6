"""``ogahc-nx experiment NAME``: reproduce one of the paper's experiments.

The experiments are those of :data:`ogahc_nx.experiments.EXPERIMENTS` whose modules
exist; each adds its own options (``ogahc-nx experiment NAME --help``).
"""
import sys

from ..validation import check_arguments


def add_parser(subparsers):
    from ..experiments import available_experiments

    parser = subparsers.add_parser(
        "experiment",
        help="reproduce an experiment of the paper (CSV, JSON summary, figures)",
        description="Reproduce an experiment of the paper. Each writes a tidy CSV of every "
                    "measured value, a JSON summary and PNG figures into --out DIR.",
    )
    sub = parser.add_subparsers(dest="experiment", metavar="NAME")
    for name, module in available_experiments().items():
        doc = getattr(module, "DESCRIPTION", None) or (module.__doc__ or name).strip().splitlines()[0]
        p = sub.add_parser(name, help=doc, description=doc)
        module.add_arguments(p)
        p.set_defaults(func=_runner(module))
    parser.set_defaults(func=lambda args: _no_experiment(parser))
    return parser


def _no_experiment(parser):
    parser.print_help(sys.stderr)
    return 2


def _runner(module):
    def run(args):
        options = {name: getattr(args, name) for name in ("n_mdps", "workers", "n_transitions", "seed")
                   if hasattr(args, name)}  # early, before any output; cli names the options
        check_arguments("experiment", **options)
        # Only user errors (InputError: the experiment modules raise ParameterError for a
        # bad option at their boundary) are one line; any other error is a bug (cli.main).
        summary = module.run(args) or {}
        for path in summary.get("outputs", []):
            print(f"wrote {path}")
        wall = summary.get("timing", {}).get("wall_seconds")
        if wall is not None:
            print(f"{args.experiment}: {wall:.1f} s")
        return 0

    return run
