"""Algorithm 1 (``ogahc_nx.agglomerative_clustering``) on cluster grids against its peers.

The graphs are the random cluster grids of Section 4 (``ogahc_nx.envs.generators.cluster_grid``:
a square grid split into Voronoi regions, one door per pair of adjacent regions) with
about 57 states per region, as in the paper's 400 states / 7 clusters. Every state-action
pair is tried once (``cluster_grid_transitions``), so the sample transition graph has the
grid's edges in both directions plus a self-loop per blocked move.

For each size, each measurement runs in a fresh subprocess (so that its peak resident
memory, ``VmHWM``, is its own) on the same transitions, written once by this process:

* ``fast``: ``agglomerative_clustering(G, psi=-0.075)`` (the paper's ψ, off-policy N̂cut)
  and ``agglomerative_clustering(G, n_clusters=<regions>)``;
* ``literal``: ``literal_algorithm_1`` from ``tests/reference.py``, the O(n^3) test
  reference, with ψ = -0.075 and a time budget (``--literal-budget``);
* ``greedy``: ``networkx.community.greedy_modularity_communities`` on the undirected graph
  whose edge weights are the off-policy weights ``w(u, v) + w(v, u)`` (self-loops left
  out), with a time budget (``--greedy-budget``);
* ``igraph``: ``igraph.Graph.community_fastgreedy(weights=...)`` + ``as_clustering()`` on
  the same undirected graph (compiled C; the speed-of-light reference);
* ``ingest``: ``ogahc_nx.transition_graph`` of a random walk of ``--transitions`` steps on a
  ~10**5-state grid (an int64 ``(n, 3)`` array), its counting step alone, the same counts
  put in the graph by the per-triple loop (``sample_graph._fill_empty`` over a dict of
  tuples), against ``collections.Counter`` over the tuples of a 10**6 slice, scaled.

Times are medians of ``--repeats`` runs (one run when a run takes 10 s or more); the
times exclude building each method's input graph. Accordance (``ogahc_nx.accordance``) is
against the ground-truth regions. Run from the repository root::

    python benchmarks/bench_clustering.py                      # 100, 400, 10^4, 10^5 states
    python benchmarks/bench_clustering.py --quick              # 100 and 400 states, 10^6 transitions
    python benchmarks/bench_clustering.py --sizes 400 10000 --repeats 5
    python benchmarks/bench_clustering.py --profile 100000     # cProfile of the fast clustering
    python benchmarks/bench_clustering.py --ingest-only --repeats 5   # the ingestion table only

Needs the ``bench`` extra (igraph).
"""
import argparse
import cProfile
import gc
import io
import json
import math
import os
import pstats
import statistics
import sys
import tempfile
import time
from collections import Counter

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _common import (  # noqa: E402
    fmt_mib,
    fmt_ratio,
    fmt_seconds,
    markdown_table,
    median_time,
    memory,
    reset_peak,
    run_case,
)

PSI = -0.075
STATES_PER_REGION = 400 / 7  # Section 4: 20 x 20 grid, 7 clusters
SEED = 0


# -- problem instances ---------------------------------------------------------------------
def grid_shape(n_states):
    """Side length and region count of the cluster grid with about ``n_states`` states."""
    side = max(2, round(math.sqrt(n_states)))
    return side, max(1, round(side * side / STATES_PER_REGION))


def write_instance(n_states, folder):
    """Generate the cluster grid; save transitions and ground-truth labels to a .npz."""
    from ogahc_nx.envs.generators import cluster_grid, cluster_grid_transitions

    side, regions = grid_shape(n_states)
    start = time.perf_counter()
    Gc, _ = cluster_grid(side, regions, seed=SEED)
    transitions = cluster_grid_transitions(Gc, states="index")
    labels = np.empty(side * side, dtype=np.int64)
    for (x, y), c in Gc.nodes(data="cluster"):
        labels[x * side + y] = c
    path = os.path.join(folder, f"grid_{side}.npz")
    np.savez(path, transitions=transitions, labels=labels, regions=regions)
    return path, side, regions, time.perf_counter() - start


def load_instance(path):
    import ogahc_nx as ox

    data = np.load(path)
    G = ox.transition_graph(data["transitions"])
    labels = data["labels"]
    truth = [frozenset(np.flatnonzero(labels == c).tolist()) for c in range(int(data["regions"]))]
    return G, truth, int(data["regions"])


def undirected_weighted(G):
    """``{(u, v): w(u, v) + w(v, u)}`` over u != v, from the off-policy weights."""
    import ogahc_nx as ox

    out = {}
    for (u, v), w in ox.edge_weights(G, "off_policy").items():
        if u != v:
            key = (u, v) if u < v else (v, u)
            out[key] = out.get(key, 0.0) + w
    return out


def random_walk(steps, side, seed=0):
    """A random walk on a side x side grid (reflected at the border) as an (n, 3) int64
    array of ``(s, a, s')`` with ``s = x * side + y``."""
    rng = np.random.default_rng(seed)
    actions = rng.integers(0, 4, steps, dtype=np.int64)
    dx = np.array([-1, 1, 0, 0], dtype=np.int64)[actions]
    dy = np.array([0, 0, -1, 1], dtype=np.int64)[actions]
    period = 2 * side

    def fold(d):
        x = np.concatenate([[side // 2], side // 2 + np.cumsum(d)]) % period
        return np.where(x < side, x, period - 1 - x)

    states = fold(dx) * side + fold(dy)
    return np.column_stack([states[:-1], actions, states[1:]])


# -- the cases, each run in its own process ------------------------------------------------
def case_fast(path, repeats):
    import ogahc_nx as ox

    G, truth, regions = load_instance(path)
    base, _ = memory()
    reset_peak()
    out = {"nodes": G.number_of_nodes(), "edges": G.number_of_edges()}
    for name, kwargs in (("psi", {"psi": PSI}), ("k", {"n_clusters": regions})):
        t, times, P = median_time(lambda: ox.agglomerative_clustering(G, **kwargs), repeats)
        out[name] = {"seconds": t, "times": times, "clusters": len(P),
                     "accordance": ox.accordance(P, truth)}
    rss, peak = memory()
    out["peak_bytes"], out["peak_above_graph"] = peak, peak - base
    return out


def case_literal(path, repeats):
    sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests"))
    from reference import literal_algorithm_1

    import ogahc_nx as ox

    G, truth, _ = load_instance(path)
    t, times, P = median_time(lambda: literal_algorithm_1(G, psi=PSI), repeats)
    same = P == ox.agglomerative_clustering(G, psi=PSI)
    return {"seconds": t, "times": times, "clusters": len(P),
            "accordance": ox.accordance(P, truth), "same_as_fast": same,
            "peak_bytes": memory()[1]}


def case_greedy(path, repeats):
    import networkx as nx

    import ogahc_nx as ox

    G, truth, _ = load_instance(path)
    H = nx.Graph()
    H.add_nodes_from(G)
    H.add_weighted_edges_from((u, v, w) for (u, v), w in undirected_weighted(G).items())
    del G
    t, times, P = median_time(
        lambda: nx.community.greedy_modularity_communities(H, weight="weight"), repeats
    )
    return {"seconds": t, "times": times, "clusters": len(P),
            "accordance": ox.accordance(P, truth), "peak_bytes": memory()[1]}


def case_igraph(path, repeats):
    try:
        import igraph
    except ImportError:
        return {"error": "igraph not installed (pip install 'ogahc_nx[bench]')"}
    import ogahc_nx as ox

    G, truth, _ = load_instance(path)
    nodes = list(G)
    index = {v: i for i, v in enumerate(nodes)}
    pairs = undirected_weighted(G)
    g = igraph.Graph(n=len(nodes), edges=[(index[u], index[v]) for u, v in pairs])
    weights = list(pairs.values())
    del G

    def run():
        return g.community_fastgreedy(weights=weights).as_clustering()

    t, times, C = median_time(run, repeats)
    P = [frozenset(nodes[i] for i in c) for c in C]
    return {"seconds": t, "times": times, "clusters": len(P),
            "accordance": ox.accordance(P, truth), "peak_bytes": memory()[1]}


def median_fresh(fn, repeats):
    """:func:`median_time` with the previous result freed (and collected) before each run.

    Freeing a graph of 10**6 dicts takes a good part of a second: without this, each
    repeat would also time tearing down the graph of the repeat before it.
    """
    times, result = [], None
    for _ in range(max(1, repeats)):
        result = None
        gc.collect()
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), times, result


def case_ingest(steps, repeats, side=316):
    import networkx as nx

    import ogahc_nx as ox
    from ogahc_nx._gc import gc_paused
    from ogahc_nx._counts import count_triples as _count_triples
    from ogahc_nx.sample_graph import _fill_empty

    walk = random_walk(steps, side)
    base, _ = memory()
    reset_peak()
    t, times, G = median_fresh(lambda: ox.transition_graph(walk), repeats)
    peak = memory()[1]
    t_count, _, _ = median_fresh(lambda: _count_triples(walk), repeats)

    def per_triple():  # the counts as a dict of tuples, then the per-triple loop
        H = nx.DiGraph(actions=set())
        with gc_paused():
            triples, cnt = _count_triples(walk)
            _fill_empty(H, dict(zip(map(tuple, triples.tolist()), cnt.tolist())))
        return H

    t_loop, _, _ = median_fresh(per_triple, repeats)
    n_slice = min(steps, 10**6)
    part = walk[:n_slice]
    triples = list(zip(*(part[:, j].tolist() for j in range(3))))

    def count():
        return Counter(triples)

    t_counter, _, _ = median_fresh(count, repeats)
    t_tuples, _, _ = median_fresh(lambda: ox.transition_graph(triples), repeats)
    scale = steps / n_slice
    return {"steps": steps, "states": G.number_of_nodes(), "edges": G.number_of_edges(),
            "seconds": t, "times": times, "peak_above_input": peak - base,
            "count_seconds": t_count, "loop_seconds": t_loop,
            "counter_seconds": t_counter * scale, "tuples_seconds": t_tuples * scale,
            "slice": n_slice}


CASES = {"fast": case_fast, "literal": case_literal, "greedy": case_greedy,
         "igraph": case_igraph}


def profile(n_states, top=15):
    """cProfile of ``agglomerative_clustering(G, psi=PSI)`` on one instance, in process."""
    import ogahc_nx as ox

    with tempfile.TemporaryDirectory() as folder:
        path, side, regions, _ = write_instance(n_states, folder)
        G, truth, _ = load_instance(path)
    prof = cProfile.Profile()
    start = time.perf_counter()
    prof.enable()
    P = ox.agglomerative_clustering(G, psi=PSI)
    prof.disable()
    wall = time.perf_counter() - start
    print(f"{side * side} states, {regions} regions: {len(P)} clusters, "
          f"{wall:.2f} s under cProfile")
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(top)
    print(buf.getvalue())


# -- the driver ----------------------------------------------------------------------------
def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 400, 10**4, 10**5],
                        help="approximate numbers of states (default 100 400 10000 100000)")
    parser.add_argument("--repeats", type=int, default=3,
                        help="runs per measurement, median reported (default 3; 1 when >= 10 s)")
    parser.add_argument("--transitions", type=int, default=10**7,
                        help="random-walk transitions to ingest (default 10**7; 0 to skip)")
    parser.add_argument("--literal-budget", type=float, default=60.0,
                        help="seconds allowed for the literal Algorithm 1 (default 60)")
    parser.add_argument("--greedy-budget", type=float, default=300.0,
                        help="seconds allowed for greedy modularity (default 300)")
    parser.add_argument("--quick", action="store_true",
                        help="100 and 400 states, 10**6 transitions, 1 repeat")
    parser.add_argument("--profile", type=int, metavar="N_STATES",
                        help="only profile the fast clustering on about N_STATES states")
    parser.add_argument("--ingest-only", action="store_true",
                        help="only the ingestion table (--transitions rows)")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--data", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.ingest_only:
        args.sizes = []

    if args.case == "ingest":
        print(json.dumps(case_ingest(int(args.data), args.repeats)))
        return
    if args.case:
        print(json.dumps(CASES[args.case](args.data, args.repeats)))
        return
    if args.profile:
        profile(args.profile)
        return
    if args.quick:
        args.sizes, args.transitions, args.repeats = [100, 400], 10**6, 1

    script = os.path.abspath(__file__)
    common = ["--repeats", args.repeats]
    clustering, peers = [], []
    with tempfile.TemporaryDirectory() as folder:
        for n in args.sizes:
            path, side, regions, gen = write_instance(n, folder)
            states = side * side
            print(f"{states} states ({side} x {side}), {regions} regions: "
                  f"instance generated in {gen:.1f} s", file=sys.stderr, flush=True)
            fast = run_case(script, ["--case", "fast", "--data", path, *common])
            t_fast = fast["psi"]["seconds"]
            lit = run_case(script, ["--case", "literal", "--data", path, "--repeats", 1],
                           timeout=args.literal_budget)
            greedy = run_case(script, ["--case", "greedy", "--data", path, *common],
                              timeout=args.greedy_budget)
            ig = run_case(script, ["--case", "igraph", "--data", path, *common])

            if lit is None:
                lit_s = fmt_seconds(args.literal_budget, lower_bound=True)
                lit_r = fmt_ratio(args.literal_budget / t_fast, lower_bound=True)
                lit_same = "–"
            else:
                lit_s, lit_r = fmt_seconds(lit["seconds"]), fmt_ratio(lit["seconds"] / t_fast)
                lit_same = "yes" if lit["same_as_fast"] else "**no**"
            clustering.append([
                f"{states:,}", regions, f"{fast['edges']:,}",
                fmt_seconds(t_fast), fast["psi"]["clusters"], f"{fast['psi']['accordance']:.4f}",
                fmt_seconds(fast["k"]["seconds"]), f"{fast['k']['accordance']:.4f}",
                fmt_mib(fast["peak_bytes"]), lit_s, lit_r, lit_same,
            ])
            if greedy is None:
                g_s = fmt_seconds(args.greedy_budget, lower_bound=True)
                g_r = fmt_ratio(args.greedy_budget / t_fast, lower_bound=True)
                g_acc = g_k = g_mem = "–"
            else:
                g_s, g_r = fmt_seconds(greedy["seconds"]), fmt_ratio(greedy["seconds"] / t_fast)
                g_acc, g_k = f"{greedy['accordance']:.4f}", greedy["clusters"]
                g_mem = fmt_mib(greedy["peak_bytes"])
            if "error" in ig:
                i_s = i_r = i_acc = i_k = i_mem = "–"
                print(ig["error"], file=sys.stderr)
            else:
                i_s, i_r = fmt_seconds(ig["seconds"]), fmt_ratio(t_fast / ig["seconds"])
                i_acc, i_k, i_mem = f"{ig['accordance']:.4f}", ig["clusters"], fmt_mib(ig["peak_bytes"])
            peers.append([f"{states:,}", fmt_seconds(t_fast), g_s, g_r, g_k, g_acc, g_mem,
                          i_s, i_r, i_k, i_acc, i_mem])

    if args.sizes:
        print("### Algorithm 1: fast clustering and the literal transcription\n")
        print(markdown_table(
            ["states", "regions", "edges", "fast ψ s", "clusters", "acc", "fast k s", "acc k",
             "peak MiB", "literal ψ s", "literal / fast", "same partition"],
            clustering,
        ))
        print("\nfast ψ: `agglomerative_clustering(G, psi=-0.075)`; fast k: `n_clusters=regions`; "
              "acc: accordance with the ground-truth regions; peak MiB: VmHWM of the fast-case "
              "process (imports, transition graph and clustering); literal: "
              "`tests/reference.py::literal_algorithm_1` with ψ = -0.075, one run.\n")
        print("### Peers on the same graph\n")
        print(markdown_table(
            ["states", "fast ψ s", "greedy mod. s", "greedy / fast", "clusters", "acc",
             "peak MiB", "igraph fastgreedy s", "fast / igraph", "clusters", "acc", "peak MiB"],
            peers,
        ))
        print("\ngreedy mod.: `networkx.community.greedy_modularity_communities(H, weight=\"weight\")`;"
              " igraph: `community_fastgreedy(weights=...).as_clustering()`; both on the undirected "
              "graph with weights w(u, v) + w(v, u) (off-policy), stopping at maximal modularity.\n")

    if args.transitions:
        ing = run_case(script, ["--case", "ingest", "--data", args.transitions, *common])
        rate = ing["steps"] / ing["seconds"]
        print("### Ingestion\n")
        print(markdown_table(
            ["method", "transitions", "seconds", "transitions/s", "vs transition_graph"],
            [
                ["`transition_graph(int64 array)`", f"{ing['steps']:,}",
                 fmt_seconds(ing["seconds"]), f"{rate:,.0f}", "1.00×"],
                ["of which counting (`_counts.count_triples`)", f"{ing['steps']:,}",
                 fmt_seconds(ing["count_seconds"]), f"{ing['steps'] / ing['count_seconds']:,.0f}",
                 fmt_ratio(ing["count_seconds"] / ing["seconds"])],
                ["counting + dict of tuples + per-triple loop (`_fill_empty`)", f"{ing['steps']:,}",
                 fmt_seconds(ing["loop_seconds"]), f"{ing['steps'] / ing['loop_seconds']:,.0f}",
                 fmt_ratio(ing["loop_seconds"] / ing["seconds"])],
                [f"`Counter` over tuples ({ing['slice']:,} slice, scaled)", f"{ing['steps']:,}",
                 fmt_seconds(ing["counter_seconds"]), f"{ing['steps'] / ing['counter_seconds']:,.0f}",
                 fmt_ratio(ing["counter_seconds"] / ing["seconds"])],
                [f"`transition_graph(list of tuples)` ({ing['slice']:,} slice, scaled)",
                 f"{ing['steps']:,}", fmt_seconds(ing["tuples_seconds"]),
                 f"{ing['steps'] / ing['tuples_seconds']:,.0f}",
                 fmt_ratio(ing["tuples_seconds"] / ing["seconds"])],
            ],
            align="lrrrr",
        ))
        print(f"\nrandom walk on a 316 x 316 grid: {ing['states']:,} states, "
              f"{ing['edges']:,} edges; peak memory of the array ingestion above the input: "
              f"{fmt_mib(ing['peak_above_input'])} MiB.")


if __name__ == "__main__":
    main()
