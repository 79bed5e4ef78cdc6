"""``ogahc-nx analyse``: cluster a transition log, find its bottlenecks, write the results.

The work is done by :mod:`ogahc_nx.analysis`; this module parses the options, reads the
input (a file, or a random-policy run of a Gymnasium environment) and prints the summary.
The clustering options are checked by the pipeline
(:func:`ogahc_nx.analysis.check_parameters`), not here; this module checks only which
options go together with a file or with ``--env``.
"""
import argparse
import math
import sys
import time

from ..analysis import (
    EXACT_BETWEENNESS_LIMIT,
    OUTPUT_FILES,
    SAMPLED_BETWEENNESS_K,
    check_output_dir,
    check_parameters,
    format_summary,
    read_log,
    record_environment,
    run_analysis,
    write_outputs,
)
from ..analysis.pipeline import DEFAULT_BETWEENNESS_SEED
from ..errors import ParameterError
from ..validation import CRITERIA, PAPER_PSI, WEIGHT_SCHEMES

DESCRIPTION = """\
Read a log of transitions (s, a, s'), cluster its sample transition graph with OGAHC's
agglomerative clustering (offline, or online with --online-every), find the bottleneck
states on the boundaries between clusters, and compare them with the local maxima of
betweenness. Or, with --env, record a random-policy run of a Gymnasium environment and
analyse that.
"""

EPILOG = f"""\
files written to --out:
  partition.csv    state column(s), cluster
  bottlenecks.csv  cluster_i, cluster_j, boundary state, the cluster it is in
  betweenness.csv  rank, state, score, cluster, is_boundary, distance_to_boundary
  online.csv       one row per OGAHC update (with --online-every)
  summary.json     counts, parameters, comparison, timings, package version
  partition.png    the clusters, boundary states ringed, betweenness maxima starred
  online.png       partitions over time (with --online-every)

The files are written to a temporary directory first and moved into --out only when all
are complete. An existing --out may hold other files: only the files above are replaced
(and those of them this run does not write are removed), nothing else is touched.

defaults: off-policy Ncut linkage, psi {PAPER_PSI}, rho 0 for a complete log (smoothing keeps
an online clusterer from finding bottlenecks too early; once the whole log is in it only
blurs the estimate), rho 1 with --online-every (the paper's best online value).
Betweenness is exact up to {EXACT_BETWEENNESS_LIMIT:,} states and sampled from {SAMPLED_BETWEENNESS_K}
source states above (--betweenness-k), with seed {DEFAULT_BETWEENNESS_SEED} unless --seed is
given; summary.json records the sample and the seed.

examples:
  ogahc-nx analyse log.csv --out results
  ogahc-nx analyse log.parquet --state x y --next-state next_x next_y --out results
  ogahc-nx analyse steps.jsonl --episode episode --online-every 500 --out results
  ogahc-nx analyse --env FrozenLake-v1 --steps 20000 --seed 0 --out frozenlake
"""


def add_parser(subparsers):
    """Add the ``analyse`` subcommand to ``subparsers``; return its parser."""
    p = subparsers.add_parser(
        "analyse", help="cluster a transition log and find its bottlenecks",
        description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    src = p.add_argument_group("input (a file PATH, or --env)")
    src.add_argument("path", nargs="?", metavar="PATH",
                     help="CSV, TSV, JSON Lines, .npz or Parquet file (or Parquet directory)")
    src.add_argument("--format", choices=("csv", "tsv", "jsonl", "npz", "parquet"),
                     help="file format (default: from the extension)")
    src.add_argument("--state", nargs="+", metavar="COL", default=None,
                     help="state column(s); several give tuple states (default: state)")
    src.add_argument("--action", metavar="COL", default=None, help="action column (default: action)")
    src.add_argument("--next-state", nargs="+", metavar="COL", default=None,
                     help="successor state column(s), matching --state (default: next_state)")
    src.add_argument("--episode", metavar="COL", default=None,
                     help="read episode rows (one row per step, no --next-state): "
                          "consecutive rows of an episode make the transitions")
    src.add_argument("--env", metavar="ID", default=None,
                     help="record a random-policy run of this Gymnasium environment "
                          "instead of reading a file (e.g. FrozenLake-v1)")
    src.add_argument("--steps", type=positive_int, metavar="N", default=None,
                     help="with --env: transitions to record (default 10000)")
    add_clustering_options(p)
    out = p.add_argument_group("output")
    out.add_argument("--out", metavar="DIR", required=True, help="output directory")
    out.add_argument("--no-plot", action="store_true", help="do not draw the PNG files")
    p.set_defaults(func=run)
    return p


def add_clustering_options(p):
    """The clustering and baseline options (shared with ``ogahc-nx demo``)."""
    g = p.add_argument_group("clustering")
    g.add_argument("--criterion", choices=CRITERIA, default="ncut",
                   help="linkage criterion (default: ncut)")
    g.add_argument("--weights", choices=WEIGHT_SCHEMES, default=None,
                   help="edge weights (default: off_policy for ncut, uniform for m)")
    g.add_argument("--psi", type=real, metavar="PSI", default=None,
                   help=f"merge threshold psi (default: {PAPER_PSI}, the paper's)")
    g.add_argument("--n-clusters", type=positive_int, metavar="K", default=None,
                   help="stop at K clusters instead of using psi (offline only)")
    g.add_argument("--rho", type=non_negative_real, metavar="RHO", default=None,
                   help="smoothing rho (default: 0 offline, 1 with --online-every)")
    g.add_argument("--online-every", type=positive_int, metavar="M", default=None,
                   help="cluster online (OGAHC), re-clustering every M transitions")
    b = p.add_argument_group("betweenness baseline")
    b.add_argument("--betweenness-k", type=non_negative_int, metavar="K", default=None,
                   help=f"sample K source states (default: exact up to "
                        f"{EXACT_BETWEENNESS_LIMIT:,} states, {SAMPLED_BETWEENNESS_K} above; "
                        "0 skips the baseline)")
    b.add_argument("--seed", type=int, default=None,
                   help="seed of sampled betweenness (and of the --env run)")


def run(args):
    """Run ``ogahc-nx analyse``; return the exit code."""
    start = time.perf_counter()
    parameters = clustering_parameters(args)
    check_output_dir(args.out)  # before a long analysis, not after it
    if (args.path is None) == (args.env is None):
        raise ParameterError("give a log file PATH or --env ID (one of them)")
    cells = actions = None
    if args.env is not None:
        for name in ("format", "state", "action", "next_state", "episode"):
            if getattr(args, name) is not None:
                raise ParameterError(f"--{name.replace('_', '-')} is for log files, not --env")
        steps = 10000 if args.steps is None else args.steps
        transitions, info = record_environment(args.env, steps, seed=args.seed)
        source, actions, cells = info["source"], info["actions"], info["cells"]
        data, state_columns, title = transitions, None, args.env
    else:
        if args.steps is not None:
            raise ParameterError("--steps is for --env, not for a log file")
        data, source = read_log(
            args.path, format=args.format,
            state=_one(args.state) if args.state else "state",
            action=args.action or "action",
            next_state=_one(args.next_state) if args.next_state else None,
            episode=args.episode, ordered=args.online_every is not None,
        )
        state_columns = args.state
        from pathlib import Path

        title = Path(args.path).name
    analyse_and_report(
        data, parameters, args, source=source, read_seconds=time.perf_counter() - start,
        actions=actions, cells=cells, state_columns=state_columns, title=title,
        read_key="record" if args.env is not None else "read",
    )
    return 0


def clustering_parameters(args):
    """The clustering options of ``args``, checked by :func:`ogahc_nx.analysis.check_parameters`.

    Called before the input is read, so that a bad combination of options fails at once.

    Examples
    --------
    >>> import argparse
    >>> from ogahc_nx.commands.analyse import add_clustering_options, clustering_parameters
    >>> parser = argparse.ArgumentParser()
    >>> add_clustering_options(parser)
    >>> clustering_parameters(parser.parse_args(["--online-every", "500"]))["rho"]
    1
    """
    return check_parameters(
        criterion=args.criterion, weights=args.weights, psi=args.psi,
        n_clusters=args.n_clusters, rho=args.rho, online_every=args.online_every,
        betweenness_k=args.betweenness_k, seed=args.seed,
    )


def analyse_and_report(data, parameters, args, *, source, read_seconds, actions=None,
                       cells=None, state_columns=None, title=None, ground_truth=None, out=None,
                       header=True, read_key="read"):
    """Analyse ``data`` with the checked ``parameters``, write the files, print the summary.

    Returns the result (an :class:`ogahc_nx.analysis.AnalysisResult`).
    """
    out = sys.stdout if out is None else out
    result = run_analysis(data, parameters, actions=actions, ground_truth=ground_truth,
                          progress=True)
    result.timings[read_key] = read_seconds
    result.source, result.cells, result.state_columns = source, cells, state_columns
    if not args.no_plot:
        _use_agg()
    files = write_outputs(result, args.out, plot=not args.no_plot, title=title)
    name = source.get("path") or f"{source['env']}, {source['steps']:,} random steps"
    if header:
        print(f"ogahc-nx analyse: {name}", file=out)
    print(format_summary(result, out_dir=args.out, files=files), file=out)
    return result


def _one(columns):
    return columns[0] if len(columns) == 1 else list(columns)


def _use_agg():
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")


# -- argument types ------------------------------------------------------------------------


def real(text):
    """A finite or infinite real number, not NaN."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if math.isnan(x):
        raise argparse.ArgumentTypeError("must be a number, not NaN")
    return x


def non_negative_real(text):
    x = real(text)
    if x < 0 or math.isinf(x):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return x


def positive_int(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {n}")
    return n


def non_negative_int(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be at least 0, got {n}")
    return n


__all__ = ["add_parser", "run", "OUTPUT_FILES"]
