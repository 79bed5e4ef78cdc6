"""``ogahc-nx analyse``: cluster a transition log, find its bottlenecks, write the results.

The work is done by :mod:`ogahc_nx.analysis`; this module parses the options, reads the
input (a file, or a random-policy run of a Gymnasium environment) and prints the summary.
The clustering options are checked by the pipeline
(:func:`ogahc_nx.analysis.check_parameters`), not here; this module checks only which
options go together with a file or with ``--env``.
"""
import argparse
import sys
import time

import networkx as nx
import numpy as np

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
from ..abstractions import ACTION_ABSTRACTIONS, SELF_LOOPS, abstract_transitions
from ..absorbing import TERMINAL_HANDLING
from ..analysis.pipeline import DEFAULT_BETWEENNESS_SEED
from ..analysis.recording import refuse_only_self_loops
from ..analysis.summary import console_text, format_clusters, state_warning
from ..errors import ParameterError
from ..validation import CRITERIA, M_PSI, PAPER_PSI, WEIGHT_SCHEMES
from .analyse_inputs import (
    action_labelling,
    check_flag_options,
    check_terminal_states,
    column_option,
    decoded_log,
    decoder_of,
    episode_ends,
    flagged_terminal_states,
    parse_env_kwargs,
    parse_state,
    preprocessing_of,
    state_abstraction,
    with_decoder,
)
from .argtypes import non_negative_int, positive_int, positive_real, real, real_or_auto

DESCRIPTION = """\
Read a log of transitions (s, a, s'), cluster its sample transition graph with OGAHC's
agglomerative clustering (offline, or online with --online-every), find the bottleneck
states on the boundaries between clusters, and compare them with the local maxima of
betweenness. Or, with --env, record a random-policy run of a Gymnasium environment and
analyse that.
"""

EPILOG = f"""\
files written to --out:
  partition.csv    one column per state component, cluster
  bottlenecks.csv  cluster_i, cluster_j, boundary state, the cluster it is in
  betweenness.csv  rank, state, score, cluster, is_boundary, distance_to_boundary
  online.csv       one row per OGAHC update (with --online-every)
  summary.json     counts, parameters, comparison, timings, package version
  partition.png    the clusters, boundary states ringed, betweenness maxima starred
  clusters.png     the cluster graph: one node per cluster, lines ~ connectivity mass
  online.png       partitions over time (with --online-every)
  profile.png      clusters and door ratio against psi, the stop taken marked (offline)

The files are written to a temporary directory first and moved into --out only when all
are complete. An existing --out may hold other files: only the files above are replaced
(and those of them an earlier run wrote and this run does not are removed), nothing else
is touched, and an input file is never replaced.

defaults: off-policy Ncut linkage, psi auto offline (the door-ratio stop: the level of the
merge hierarchy whose clusters are separated by much thinner cuts than the cuts inside them;
one cluster where there is none); with --online-every psi {PAPER_PSI} (with --criterion m:
uniform weights, psi {M_PSI:g}), rho 0 for a complete log (smoothing keeps
an online clusterer from finding bottlenecks too early; once the whole log is in it only
blurs the estimate), rho 1 with --online-every (the paper's best online value).
Betweenness is exact up to {EXACT_BETWEENNESS_LIMIT:,} states and sampled from {SAMPLED_BETWEENNESS_K}
source states above (--betweenness-k), with seed {DEFAULT_BETWEENNESS_SEED} unless --seed is
given; summary.json records the sample and the seed.

Every file and summary field is explained in docs/outputs.md.

examples:
  ogahc-nx analyse log.csv --out results
  ogahc-nx analyse log.parquet --state x y --next-state next_x next_y --out results
  ogahc-nx analyse steps.jsonl --episode episode --online-every 500 --out results
  ogahc-nx analyse --env FrozenLake-v1 --steps 20000 --seed 0 --out frozenlake
  ogahc-nx analyse --env FrozenLake-v1 --env-kwargs map_name=8x8 is_slippery=false --out lake8
  ogahc-nx analyse --env minigrid:MiniGrid-FourRooms-v0 --env-kwargs max_steps=10000 \\
      --state-attr agent_pos --reset-seed 0 --action-subset 0 1 2 --self-loops drop \\
      --steps 30000 --out fourrooms
  ogahc-nx analyse --env MountainCar-v0 --cell-size 0.1 0.01 --repeat-action 10 --out car
  ogahc-nx analyse --env ogahc_nx/ContinuousRooms-v0 --kmeans 300 --repeat-action 5 --out rooms
  ogahc-nx analyse --minari D4RL/pointmaze/umaze-v2 --state-key achieved_goal --cell-size 0.5 --out umaze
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
    src.add_argument("--scheduler", metavar="ADDRESS", default=None,
                     help="count a partitioned Parquet data set (a directory or a glob) on the "
                          "Dask cluster at ADDRESS, or 'local' for a LocalCluster (needs the "
                          "'distributed' extra; not with --online-every)")
    src.add_argument("--minari", metavar="ID", default=None,
                     help="read this Minari data set from the local store "
                          "(MINARI_DATASETS_PATH; get it first with `minari download ID`)")
    env = p.add_argument_group("environment (with --env)")
    env.add_argument("--env-kwargs", nargs="+", metavar="KEY=VALUE", default=None,
                     help="keyword arguments of gymnasium.make; VALUE is read as JSON when it "
                          "is JSON (numbers, true/false/null, lists, objects), else as a string "
                          "(e.g. map_name=8x8 is_slippery=false)")
    env.add_argument("--repeat-action", type=positive_int, metavar="K", default=None,
                     help="hold each random action for K steps (default 1)")
    env.add_argument("--action-subset", nargs="+", type=int, metavar="A", default=None,
                     help="draw the random actions from these discrete actions only")
    env.add_argument("--reset-seed", type=int, metavar="N", default=None,
                     help="reset every episode with seed N (MiniGrid draws a new layout at "
                          "every reset otherwise)")
    st = p.add_argument_group("states and actions (--env, --minari; abstractions also for files)")
    st.add_argument("--state-key", metavar="KEY", default=None,
                    help="the entry of a Dict observation that is the state (e.g. observation)")
    st.add_argument("--state-dims", dest="dims", nargs="+", type=int, metavar="I", default=None,
                    help="keep these components of a vector observation")
    st.add_argument("--state-attr", metavar="NAME", default=None,
                    help="with --env: read the state from env.unwrapped.NAME after every "
                         "reset and step (e.g. agent_pos of MiniGrid)")
    st.add_argument("--cell-size", nargs="+", type=positive_real, metavar="H", default=None,
                    help="grid abstraction of continuous states: cells of side H (one per "
                         "component, or one for all)")
    st.add_argument("--cell-origin", nargs="+", type=real, metavar="O", default=None,
                    help="a corner of cell 0 (default 0)")
    st.add_argument("--kmeans", type=positive_int, metavar="N", default=None,
                    help="k-means abstraction of continuous states: the nearest of N centres "
                         "(seeded by --seed)")
    st.add_argument("--action-abstraction", choices=ACTION_ABSTRACTIONS, default="auto",
                    help="labels of continuous actions: none (one label), sign (sign "
                         "pattern), grid (cells of --action-cell-size); auto keeps discrete "
                         "actions and gives continuous ones one label (default)")
    st.add_argument("--action-cell-size", nargs="+", type=positive_real, metavar="H", default=None,
                    help="cell side of --action-abstraction grid")
    st.add_argument("--self-loops", choices=SELF_LOOPS, default=None,
                    help="transitions that stay in their (abstract) state: default drop with "
                         "an abstraction, keep otherwise")
    st.add_argument("--terminal-states", nargs="+", metavar="S", default=None,
                    help="terminal states of a log file (JSON values, e.g. 5 or [3,4]), or "
                         "'last' for the last state of every episode; --env and --minari "
                         "know them from `terminated`")
    st.add_argument("--terminated", metavar="COL", default=None,
                    help="a log file's column that is true where an episode ended by "
                         "termination: the next state of such a row is terminal")
    st.add_argument("--truncated", metavar="COL", default=None,
                    help="with --terminated: the column that is true where an episode was "
                         "cut off (a time limit); such a row ends no episode by termination")
    st.add_argument("--one-hot", action="store_true",
                    help="observations (the state columns of a file) are one-hot vectors: "
                         "the state is the index of the one")
    st.add_argument("--state-fn", metavar="MODULE:FUNC", default=None,
                    help="make the state with FUNC of MODULE (imported from PYTHONPATH or "
                         "the current directory): it gets one observation (a file's state "
                         "value, a tuple for several columns) and returns a hashable state")
    st.add_argument("--terminal", choices=TERMINAL_HANDLING, default="attach",
                    help="how terminal states are clustered: attach (left out, then added to "
                         "the cluster they are entered from most; default), separate, cluster")
    add_clustering_options(p)
    out = p.add_argument_group("output")
    out.add_argument("--out", metavar="DIR", required=True, help="output directory")
    out.add_argument("--ground-truth", metavar="FILE", default=None,
                     help="a known partition, as a CSV in the format of partition.csv (state "
                          "columns, then cluster): scores the clusters (accordance, adjusted "
                          "Rand index) and the boundaries and betweenness maxima against it")
    out.add_argument("--no-plot", action="store_true", help="do not draw the PNG files")
    out.add_argument("--grid-shape", nargs=2, type=positive_int, metavar=("ROWS", "COLS"),
                     default=None, help="draw integer states as the cells of a ROWS x COLS "
                     "grid: state s at row s // COLS, column s %% COLS")
    p.set_defaults(func=run)
    return p


def add_clustering_options(p):
    """The clustering and baseline options (shared with ``ogahc-nx demo``)."""
    g = p.add_argument_group("clustering")
    g.add_argument("--criterion", choices=CRITERIA, default="ncut",
                   help="linkage criterion (default: ncut)")
    g.add_argument("--weights", choices=WEIGHT_SCHEMES, default=None,
                   help="edge weights (default: off_policy for ncut, uniform for m)")
    g.add_argument("--psi", type=real_or_auto, metavar="PSI", default=None,
                   help="merge threshold psi, or 'auto': stop where the doors between clusters "
                        "are much thinner than the cuts inside them, whatever the graph's size "
                        f"(default: auto offline; with --online-every {PAPER_PSI}, the paper's, "
                        f"for ncut, {M_PSI:g} for m, whose linkage is >= 0)")
    g.add_argument("--refine", action="store_true",
                   help="afterwards move states across cluster boundaries while that lowers "
                        "the k-way Ncut (offline, ncut only)")
    g.add_argument("--n-clusters", type=positive_int, metavar="K", default=None,
                   help="stop at K clusters instead of using psi (offline only)")
    g.add_argument("--rho", type=real, metavar="RHO", default=None,
                   help="smoothing rho (default: 0 offline, 1 with --online-every)")
    g.add_argument("--online-every", type=positive_int, metavar="M", default=None,
                   help="cluster online (OGAHC), re-clustering every M transitions")
    g.add_argument("--engine", choices=("auto", "python", "numba"), default="auto",
                   help="who runs the clustering: the compiled kernel (numba, the 'fast' extra) "
                        "or the Python reference; same results (default: auto, numba if installed)")
    b = p.add_argument_group("betweenness baseline")
    b.add_argument("--betweenness-k", type=non_negative_int, metavar="K", default=None,
                   help=f"sample K source states (default: exact up to "
                        f"{EXACT_BETWEENNESS_LIMIT:,} states, {SAMPLED_BETWEENNESS_K} above; "
                        "0 skips the baseline)")
    b.add_argument("--compare", metavar="METHODS", default=None,
                   help="community methods to run next to the clustering, comma-separated: "
                        "louvain, leiden (the 'leiden' extra), greedy_modularity, "
                        "label_propagation; their clusters, ARI and boundaries against ours")
    b.add_argument("--nx-backend", metavar="NAME", default=None,
                   help="NetworkX backend computing the betweenness, e.g. parallel (nx-parallel) "
                        "or cugraph (nx-cugraph, on a GPU)")
    b.add_argument("--seed", type=int, default=None,
                   help="seed of sampled betweenness (and of the --env run)")


def run(args):
    """Run ``ogahc-nx analyse``; return the exit code."""
    start = time.perf_counter()
    parameters = clustering_parameters(args)
    check_output_dir(args.out, reads=[args.path, args.ground_truth])  # before a long analysis
    truth = None
    if args.ground_truth is not None:
        from ..io import read_partition

        truth = read_partition(args.ground_truth)
    sources = [x for x in (args.path, args.env, args.minari) if x is not None]
    if len(sources) != 1:
        raise ParameterError("give a log file PATH or --env ID or --minari ID (one of them)")
    abstraction = state_abstraction(args)
    action_labels = action_labelling(args)
    decoder = decoder_of(args)  # before reading: an unimportable --state-fn fails at once
    check_flag_options(args)
    cells = actions = terminal = None
    preprocessing = preprocessing_of(args, abstraction)
    if args.env is None:
        for name in ("steps", "env_kwargs", "repeat_action", "action_subset", "reset_seed",
                     "state_attr"):
            if getattr(args, name) is not None:
                raise ParameterError(f"--{name.replace('_', '-')} is for --env")
    if args.env is not None or args.minari is not None:
        for name in ("format", "state", "action", "next_state", "episode", "terminal_states",
                     "scheduler", "terminated", "truncated"):
            if getattr(args, name) is not None:
                raise ParameterError(f"--{name.replace('_', '-')} is for log files, not "
                                     f"{'--env' if args.env else '--minari'}")
    elif args.state_key is not None or args.dims is not None:
        raise ParameterError("--state-key and --state-dims are for --env and --minari; "
                             "a log file chooses its state columns with --state")
    if args.env is not None:
        steps = 10000 if args.steps is None else args.steps
        transitions, info = record_environment(
            args.env, steps, seed=args.seed, env_kwargs=parse_env_kwargs(args.env_kwargs),
            progress=True, state_key=args.state_key, dims=args.dims,
            state_attr=args.state_attr, abstraction=abstraction,
            action_abstraction=action_labels, self_loops=args.self_loops,
            repeat_action=args.repeat_action or 1, action_subset=args.action_subset,
            reset_seed=args.reset_seed, state_fn=decoder,
        )
        source, actions, cells = info["source"], info["actions"], info["cells"]
        terminal, preprocessing = info["terminal_states"], info["preprocessing"]
        if decoder is not None:
            preprocessing = with_decoder(preprocessing or preprocessing_of(args, abstraction), args)
        data, state_columns, title = transitions, None, args.env
    elif args.minari is not None:
        if args.online_every is not None:
            raise ParameterError("--online-every needs transitions in order; --minari reads "
                                 "a data set into its sample transition graph")
        from ..io import read_minari

        data = read_minari(args.minari, state_key=args.state_key, dims=args.dims,
                           abstraction=abstraction, action_abstraction=action_labels,
                           self_loops=args.self_loops, state_fn=decoder)
        source = dict(data.graph["source"])
        terminal = data.graph.get("terminal_states", set())
        state_columns, title = None, args.minari
    else:
        data, source = read_log(
            args.path, format=args.format,
            state=column_option(args.state) if args.state else "state",
            action=args.action or "action",
            next_state=column_option(args.next_state) if args.next_state else None,
            episode=args.episode,
            ordered=args.online_every is not None or abstraction is not None
            or args.self_loops is not None or args.action_abstraction != "auto"
            or args.terminal_states == ["last"] or decoder is not None,
            scheduler=args.scheduler,
        )
        if args.terminal_states is not None and len(args.terminal_states) > 1 and (
                "last" in args.terminal_states):
            raise ParameterError("--terminal-states last stands alone (the last state of every "
                                 "episode); give it without other states, or write the state "
                                 "named last as '\"last\"'")
        if args.terminal_states == ["last"]:
            terminal = episode_ends(data)
        elif args.terminal_states is not None:
            terminal = {parse_state(text) for text in args.terminal_states}
        if args.terminated is not None:
            terminal = flagged_terminal_states(args)
            source.update({k: getattr(args, k) for k in ("terminated", "truncated")
                           if getattr(args, k) is not None})
        if decoder is not None:
            data, terminal = decoded_log(data, terminal, decoder, args)
        if not isinstance(data, nx.DiGraph) and (
                abstraction is not None or args.self_loops is not None
                or args.action_abstraction != "auto"):
            if isinstance(data, np.ndarray):
                data = list(map(tuple, data.tolist()))
            n_raw = len(data)
            data = abstract_transitions(data, abstraction=abstraction, actions=action_labels,
                                        self_loops=args.self_loops)
            preprocessing["self_loops_dropped"] = n_raw - len(data)
            refuse_only_self_loops(n_raw, data, abstraction)
            if terminal and abstraction is not None:
                terminal = {abstraction(t) for t in terminal}
        if args.terminal_states is not None and args.terminal_states != ["last"]:
            check_terminal_states(terminal, data, args.terminal_states)
        state_columns = args.state if abstraction is None and decoder is None else None
        from pathlib import Path

        title = Path(args.path).name
    analyse_and_report(
        data, parameters, args, source=source, read_seconds=time.perf_counter() - start,
        actions=actions, cells=cells, state_columns=state_columns, title=title,
        read_key="record" if args.env is not None else "read", terminal_states=terminal,
        abstraction=abstraction, preprocessing=preprocessing, listing=True,
        ground_truth=truth, ground_truth_path=args.ground_truth,
    )
    return 0


def _cluster_count_note(result):
    """Why a run with ``n_clusters`` has another number of clusters, or None."""
    p = result.parameters
    k, n = p.get("n_clusters"), len(result.partition)
    if k is None or n == k:
        return None
    terminal = result.terminal_states
    alone = sum(1 for c in result.partition if c <= terminal) if terminal else 0
    if alone and p.get("terminal") == "separate":
        return (f"{n} clusters, not --n-clusters {k}: --n-clusters counts the clusters of the "
                f"non-terminal states ({n - alone}); --terminal separate adds the {alone} "
                "terminal states as clusters of their own")
    return (f"{n} clusters, not --n-clusters {k}: only clusters joined by a transition merge, "
            f"and the graph has {nx.number_weakly_connected_components(result.graph)} weakly "
            "connected components (without terminal states, if they are left out)")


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
        terminal=getattr(args, "terminal", "attach"),
        engine=args.engine, nx_backend=args.nx_backend, refine=args.refine,
        compare=args.compare,
    )


def analyse_and_report(data, parameters, args, *, source, read_seconds, actions=None,
                       cells=None, state_columns=None, title=None, ground_truth=None, out=None,
                       header=True, read_key="read", terminal_states=None, abstraction=None,
                       preprocessing=None, listing=False, ground_truth_path=None):
    """Analyse ``data`` with the checked ``parameters``, write the files, print the summary.

    Returns the result (an :class:`ogahc_nx.analysis.AnalysisResult`).
    """
    out = sys.stdout if out is None else out
    result = run_analysis(data, parameters, actions=actions, ground_truth=ground_truth,
                          progress=True, terminal_states=terminal_states)
    if ground_truth_path is not None:
        _check_truth_covers(ground_truth, result.graph, ground_truth_path)
    warning = state_warning(result)
    if warning:
        print(console_text(warning), file=sys.stderr)
    result.timings[read_key] = read_seconds
    if getattr(args, "grid_shape", None) is not None:
        from ..draw import grid_shape_cells

        cells = grid_shape_cells(result.graph, args.grid_shape)
    result.source, result.cells, result.state_columns = source, cells, state_columns
    result.abstraction, result.preprocessing = abstraction, preprocessing
    note = _cluster_count_note(result)
    if note:
        result.notes.append(note)
    if not args.no_plot:
        _use_agg()
    files = write_outputs(result, args.out, plot=not args.no_plot, title=title)
    if "path" in source:
        name = source["path"]
    elif "minari" in source:
        name = f"Minari data set {source['minari']}, {source['steps']:,} steps"
    else:
        name = f"{source['env']}, {source['steps']:,} random steps"
    if header:
        print(console_text(f"ogahc-nx analyse: {name}"), file=out)
    print(console_text(format_summary(result, out_dir=args.out, files=files)), file=out)
    if listing:
        print(file=out)
        print(console_text(format_clusters(result)), file=out)
    return result


def _check_truth_covers(truth, G, path):
    """Refuse a ground truth that has no cluster for some states of the analysed graph."""
    known = set().union(*truth)
    missing = [v for v in G if v not in known]
    if missing:
        shown = ", ".join(repr(v) for v in missing[:3]) + (", ..." if len(missing) > 3 else "")
        raise ParameterError(
            f"--ground-truth {path}: no cluster for {len(missing):,} of the "
            f"{G.number_of_nodes():,} states of the log ({shown}); its states must be those "
            "of partition.csv (the same columns and values)")


def _use_agg():
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")


__all__ = ["add_parser", "run", "OUTPUT_FILES"]
