"""``ogahc-nx demo``: ``ogahc-nx analyse`` on the example log shipped with the package.

The log is a logged trajectory of a cluster-grid MDP of Section 4 whose hidden clusters
are known (:data:`ogahc_nx.analysis.DEMO_MDP`), so the demo also reports how well the
clusters and boundaries match the ground truth. It needs no file of the user's and
finishes in a few seconds.
"""
import argparse
import shlex
import sys
import time

from ..analysis import (
    DEMO_COLUMNS,
    DEMO_MDP,
    DEMO_TRAJECTORY,
    check_output_dir,
    demo_ground_truth,
    demo_log_path,
    read_log,
)
from ..partitions import canonical_order
from .analyse import add_clustering_options, analyse_and_report, clustering_parameters

DEFAULT_OUT = "ogahc-demo"

DESCRIPTION = f"""\
Analyse the example log shipped with ogahc_nx: {DEMO_TRAJECTORY['n']:,} transitions of a
random agent in a {DEMO_MDP['size']} x {DEMO_MDP['size']} cluster-grid MDP with
{DEMO_MDP['n_clusters']} hidden clusters (Section 4 of the paper). Writes the files of
`ogahc-nx analyse` to --out (default ./{DEFAULT_OUT}/), prints the clusters and their
bottleneck boundaries, and compares them with the MDP's true clusters and doors.
"""


def add_parser(subparsers):
    """Add the ``demo`` subcommand to ``subparsers``; return its parser."""
    p = subparsers.add_parser(
        "demo", help="analyse the example log shipped with the package",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", metavar="DIR", default=DEFAULT_OUT,
                   help=f"output directory (default: {DEFAULT_OUT}); only the files of "
                        "`ogahc-nx analyse` in it are replaced")
    p.add_argument("--no-plot", action="store_true", help="do not draw the PNG files")
    add_clustering_options(p)
    p.set_defaults(func=run)
    return p


def run(args, out=None):
    """Run ``ogahc-nx demo``; return the exit code."""
    parameters = clustering_parameters(args)
    check_output_dir(args.out)  # before a long analysis, not after it
    out = sys.stdout if out is None else out
    start = time.perf_counter()
    path = demo_log_path()
    data, source = read_log(path, **DEMO_COLUMNS, ordered=args.online_every is not None)
    read_seconds = time.perf_counter() - start
    mdp = ", ".join(f"{k}={v!r}" for k, v in DEMO_MDP.items())
    print(f"ogahc-nx demo: {DEMO_TRAJECTORY['n']:,} logged transitions of a random agent in "
          f"ClusterGridMDP({mdp})", file=out)
    print(f"same as: {_equivalent_command(path, args)}", file=out)
    result = analyse_and_report(
        data, parameters, args, source={**source, "demo_mdp": dict(DEMO_MDP),
                            "demo_trajectory": dict(DEMO_TRAJECTORY)},
        read_seconds=read_seconds, state_columns=DEMO_COLUMNS["state"],
        title="example log", ground_truth=demo_ground_truth(), out=out, header=False,
    )
    print(file=out)
    print(format_clusters(result), file=out)
    return 0


def format_clusters(result):
    """The clusters (size and extent) and the boundary of each connected pair."""
    label = {v: i for i, c in enumerate(result.partition) for v in c}
    lines = ["clusters (cells (x, y)):"]
    for i, c in enumerate(result.partition):
        xs, ys = [v[0] for v in c], [v[1] for v in c]
        nbrs = sorted({j for p in result.bottlenecks for j in p if i in p} - {i})
        lines.append(f"  {i}: {len(c):3d} states, x {min(xs)}-{max(xs)}, y {min(ys)}-{max(ys)}; "
                     f"borders {', '.join(map(str, nbrs)) or 'none'}")
    lines.append("bottleneck boundaries (boundary states in cluster i | in cluster j):")
    for (i, j), states in result.bottlenecks.items():
        side_i = " ".join(_cell(v) for v in canonical_order(s for s in states if label[s] == i))
        side_j = " ".join(_cell(v) for v in canonical_order(s for s in states if label[s] == j))
        lines.append(f"  {i}-{j}: {side_i} | {side_j}")
    return "\n".join(lines)


def _cell(v):
    return f"({v[0]},{v[1]})"


def _equivalent_command(path, args):
    words = ["ogahc-nx", "analyse", path, "--state", *DEMO_COLUMNS["state"],
             "--next-state", *DEMO_COLUMNS["next_state"]]
    for opt in ("criterion", "weights", "psi", "n_clusters", "rho", "online_every",
                "betweenness_k", "seed"):
        value = getattr(args, opt)
        if value is not None and not (opt == "criterion" and value == "ncut"):
            words += [f"--{opt.replace('_', '-')}", str(value)]
    words += ["--out", args.out] + (["--no-plot"] if args.no_plot else [])
    return " ".join(shlex.quote(w) for w in words)
