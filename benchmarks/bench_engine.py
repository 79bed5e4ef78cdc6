"""The compiled engine (``engine="numba"``) against the Python engine, igraph and greedy modularity.

The scale targets of the compiled engine, each measured as a ratio against its peer in
the same run, on the cluster grids of ``bench_clustering.py`` (about 57 states per
region, every state-action pair tried once, ψ = -0.075, off-policy N̂cut):

* ``graph``: ``agglomerative_clustering(G, psi=-0.075, engine=...)`` from the transition
  graph, reading the weights out of the ``nx.DiGraph`` included, for both engines;
* ``kernel``: the kernel alone, on the weights already as arrays
  (``ogahc_nx._kernel.Kernel(...).run(psi)``);
* ``arrays``: the array path for large logs, ``Agglomeration.from_transitions(array)``
  + ``run`` (counts straight from the ``(n, 3)`` array into the kernel, no DiGraph);
* ``igraph``: ``community_fastgreedy(weights=...)`` + ``as_clustering()`` on its prebuilt
  undirected graph (weights w(u, v) + w(v, u)); ``greedy``: NetworkX's
  ``greedy_modularity_communities`` on the same graph (with a time budget);
* ``online``: ``OGAHC.update`` of 500 transitions at 10^5 states after all the others
  (the previous partition as constraint), ρ = 0 and ρ = 2 (SMOOTH's weights included),
  per engine;
* ``compile``: the first call's cost in a fresh process — with an empty Numba cache
  (compilation) and with the cache filled (loading);
* ``--analyse N``: ``ogahc-nx analyse`` end to end on a ``.npz`` log of N transitions
  spread uniformly over the states of a grid with ``--analyse-states`` states (every
  state-action pair about N / (4 · states) times), wall time and peak memory of the
  command's process, next to the same command with ``--engine python``.

Each case runs in a fresh subprocess (its own peak memory, ``VmHWM``); times are medians
of ``--repeats``. Run from the repository root::

    python benchmarks/bench_engine.py                          # 10^4 and 10^5 states
    python benchmarks/bench_engine.py --sizes 1000000 --repeats 1 --no-python --no-greedy
    python benchmarks/bench_engine.py --quick
    python benchmarks/bench_engine.py --analyse 10000000 --analyse-states 1000000

Needs the ``bench`` extra (igraph, numba, psutil).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _common import fmt_mib, fmt_ratio, fmt_seconds, load_average, markdown_table, median_time, memory, run_case  # noqa: E402
from bench_clustering import PSI, case_greedy, case_igraph, load_instance, write_instance  # noqa: E402


def case_graph(path, repeats, engine):
    import ogahc_nx as ox

    G, truth, _ = load_instance(path)
    ox.agglomerative_clustering(ox.transition_graph([(0, 0, 1), (1, 0, 0)]), psi=0, engine=engine)
    t, times, P = median_time(lambda: ox.agglomerative_clustering(G, psi=PSI, engine=engine), repeats)
    return {"seconds": t, "times": times, "clusters": len(P), "accordance": ox.accordance(P, truth),
            "peak_bytes": memory()[1], "nodes": G.number_of_nodes(), "edges": G.number_of_edges()}


def case_kernel(path, repeats):
    import ogahc_nx as ox
    from ogahc_nx._kernel import Kernel

    G, truth, _ = load_instance(path)
    agg = ox.Agglomeration(G)
    n, edges = agg.n, agg._edges
    labels = np.zeros((0, n), dtype=np.int64)
    Kernel(2, np.array([0]), np.array([1]), np.array([1.0]), np.array([1.0, 0.0]), "ncut",
           np.zeros((0, 2), dtype=np.int64)).run(PSI, None)

    def run():
        k = Kernel(n, *edges, "ncut", labels)
        k.run(PSI, None)
        return k

    t, times, k = median_time(run, repeats)
    return {"seconds": t, "times": times, "clusters": k.n_clusters, "peak_bytes": memory()[1]}


def case_arrays(path, repeats):
    import ogahc_nx as ox

    data = np.load(path)
    transitions = data["transitions"]
    labels = data["labels"]
    ox.Agglomeration.from_transitions(np.array([[0, 0, 1], [1, 0, 0]])).run(psi=0, engine="numba")  # (loads the kernel)

    def run():
        return ox.Agglomeration.from_transitions(transitions).run(psi=PSI)

    t, times, P = median_time(run, repeats)
    truth = [frozenset(np.flatnonzero(labels == c).tolist()) for c in range(int(data["regions"]))]
    return {"seconds": t, "times": times, "clusters": len(P), "accordance": ox.accordance(P, truth),
            "peak_bytes": memory()[1]}


def case_online(path, repeats, engine, batch=500):
    """``OGAHC.update`` at the instance's size: all transitions but the last ones first
    (the previous partition), then ``repeats`` timed updates of ``batch`` transitions each
    (OGAHC's ``every`` in the paper), for rho = 0 and rho = 2."""
    import ogahc_nx as ox

    T = np.load(path)["transitions"]
    T = T[np.random.default_rng(0).permutation(len(T))]
    first = len(T) - batch * (repeats + 1)
    out = {}
    for rho in (0, 2):  # every (s, a) was tried about once: rho = 2 smooths nearly all
        clusterer = ox.OGAHC(rho=rho, neighbors="hops", engine=engine, history=0)
        clusterer.update(T[:first])
        clusterer.update(T[first:first + batch])  # not timed: loads or compiles the kernels
        times = []
        for r in range(1, repeats + 1):
            start = time.perf_counter()
            clusterer.update(T[first + r * batch:first + (r + 1) * batch])
            times.append(time.perf_counter() - start)
        out[str(rho)] = {"seconds": float(np.median(times)), "times": times,
                         "clusters": len(clusterer.partition),
                         "smooth_seconds": _smooth_seconds(clusterer, engine)}
    return out


def _smooth_seconds(clusterer, engine):
    """Seconds of SMOOTH's weights alone, as the clusterer's engine computes them."""
    from ogahc_nx.online import _node_counts
    from ogahc_nx.smoothing import smoothed_weighted_edges

    G, start = clusterer.graph, time.perf_counter()
    if engine == "numba":
        from ogahc_nx._smooth_arrays import smoothed_edge_arrays

        smoothed_edge_arrays(G, clusterer._counts, clusterer.rho, "off_policy", neighbors="hops")
    else:
        list(smoothed_weighted_edges(G, clusterer.rho, _node_counts(G), "off_policy", neighbors="hops"))
    return time.perf_counter() - start


def case_compile(path, repeats):
    """First call in this (fresh) process: compile or load from the cache."""
    start = time.perf_counter()
    import ogahc_nx as ox

    G = ox.transition_graph([(0, 0, 1), (1, 0, 2), (2, 0, 0)])
    imported = time.perf_counter()
    ox.agglomerative_clustering(G, psi=0, engine="numba")
    first = time.perf_counter()
    ox.agglomerative_clustering(G, psi=0, engine="numba")
    second = time.perf_counter()
    return {"import": imported - start, "first": first - imported, "second": second - first}


CASES = {"kernel": case_kernel, "arrays": case_arrays, "igraph": case_igraph, "greedy": case_greedy,
         "compile": case_compile}


def write_large_instance(n_states, folder, seed=0):
    """A cluster grid built in NumPy (for 10**6 states and more, where the reference
    generator of ``bench_clustering.py`` takes many minutes): the same construction —
    cells join their nearest of ``regions`` random centres, 4-neighbours in one region
    are connected, one door per pair of adjacent regions (the first such pair of cells in
    row-major order, not a random one) — and every state-action pair tried once."""
    from scipy.spatial import cKDTree

    from bench_clustering import grid_shape

    start = time.perf_counter()
    side, regions = grid_shape(n_states)
    rng = np.random.default_rng(seed)
    centres = rng.choice(side * side, regions, replace=False)
    cells = np.indices((side, side)).reshape(2, -1).T
    _, label = cKDTree(cells[centres]).query(cells)
    s = np.arange(side * side)
    x, y = s // side, s % side
    rows = []
    for a, (dx, dy) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1))):
        x2, y2 = x + dx, y + dy
        inside = (x2 >= 0) & (x2 < side) & (y2 >= 0) & (y2 < side)
        t = np.where(inside, np.clip(x2, 0, side - 1) * side + np.clip(y2, 0, side - 1), s)
        rows.append((s, a, t, inside & (label[s] == label[t])))
    # doors: the first boundary pair (u < v) of every pair of adjacent regions
    us = np.concatenate([r[0][~r[3] & (r[0] != r[2])] for r in rows])
    vs = np.concatenate([r[2][~r[3] & (r[0] != r[2])] for r in rows])
    keep = us < vs
    us, vs = us[keep], vs[keep]
    lu, lv = label[us], label[vs]
    pair = np.minimum(lu, lv) * regions + np.maximum(lu, lv)
    order = np.lexsort((vs, us, pair))
    first = order[np.r_[True, pair[order][1:] != pair[order][:-1]]]
    door = set(zip(us[first].tolist(), vs[first].tolist()))
    out = []
    for s_, a, t, ok in rows:
        pairs_lo, pairs_hi = np.minimum(s_, t), np.maximum(s_, t)
        is_door = np.fromiter(((u, v) in door for u, v in zip(pairs_lo.tolist(), pairs_hi.tolist())),
                              dtype=bool, count=len(s_))
        out.append(np.column_stack([s_, np.full(len(s_), a), np.where(ok | is_door, t, s_)]))
    transitions = np.concatenate(out)
    path = os.path.join(folder, f"large_{side}.npz")
    np.savez(path, transitions=transitions, labels=label, regions=regions)
    return path, side, regions, time.perf_counter() - start


def uniform_grid_log(n_transitions, n_states, seed=0):
    """``(n, 3)`` int64 transitions: uniform states of a square grid, 4 moves, walls stop."""
    side = int(round(n_states ** 0.5))
    rng = np.random.default_rng(seed)
    s = rng.integers(0, side * side, n_transitions)
    a = rng.integers(0, 4, n_transitions)
    x, y = s // side, s % side
    x2 = np.clip(x + np.array([-1, 1, 0, 0])[a], 0, side - 1)
    y2 = np.clip(y + np.array([0, 0, -1, 1])[a], 0, side - 1)
    return np.column_stack([s, a, x2 * side + y2])


#: The steps of `ogahc-nx analyse` timed in summary.json, in the order they run.
STEPS = ("read", "cluster", "bottlenecks", "betweenness", "comparison", "tables")


def analyse_benchmark(n_transitions, n_states, with_python):
    import resource

    with tempfile.TemporaryDirectory() as folder:
        log = os.path.join(folder, "log.npz")
        T = uniform_grid_log(n_transitions, n_states)
        np.savez(log, state=T[:, 0], action=T[:, 1], next_state=T[:, 2])
        del T
        rows = []
        for engine in ["numba"] + (["python"] if with_python else []):
            cmd = [sys.executable, "-m", "ogahc_nx.cli", "analyse", log, "--out",
                   os.path.join(folder, engine), "--no-plot", "--betweenness-k", "0",
                   "--engine", engine]
            start = time.perf_counter()
            out = subprocess.run(cmd, capture_output=True, text=True)
            wall = time.perf_counter() - start
            if out.returncode:
                print(out.stderr, file=sys.stderr)
                raise SystemExit(out.returncode)
            peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
            with open(os.path.join(folder, engine, "summary.json")) as f:
                timings = json.load(f)["timings"]
            rows.append([engine, f"{n_transitions:,}", fmt_seconds(wall), fmt_mib(peak),
                         *(fmt_seconds(timings.get(k)) for k in STEPS),
                         out.stdout.strip().splitlines()[1] if len(out.stdout.splitlines()) > 1 else ""])
        print(markdown_table(["engine", "transitions", "wall s", "peak MiB (max over runs so far)",
                              *(f"{k} s" for k in STEPS), "summary line"], rows,
                             align="lrrr" + "r" * len(STEPS) + "l"))
        print("\nPer-step seconds: `summary.json`'s `timings`; the rest of the wall time is the "
              "interpreter, imports, writing the summary and freeing the graph.")
        print(f"\n`ogahc-nx analyse log.npz --no-plot --betweenness-k 0` on {n_states:,} grid states")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10**4, 10**5])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--greedy-budget", type=float, default=300.0)
    parser.add_argument("--no-python", action="store_true", help="skip the Python engine")
    parser.add_argument("--no-greedy", action="store_true", help="skip greedy modularity")
    parser.add_argument("--no-online", action="store_true", help="skip the OGAHC update")
    parser.add_argument("--quick", action="store_true", help="400 and 10^4 states, 1 repeat")
    parser.add_argument("--analyse", type=int, metavar="N", default=0,
                        help="only time `ogahc-nx analyse` on a log of N transitions")
    parser.add_argument("--analyse-states", type=int, default=10**6)
    parser.add_argument("--analyse-python", action="store_true",
                        help="with --analyse: also run it with --engine python")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--data", help=argparse.SUPPRESS)
    parser.add_argument("--engine", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.case in ("graph", "online"):
        fn = case_graph if args.case == "graph" else case_online
        print(json.dumps(fn(args.data, args.repeats, args.engine)))
        return
    if args.case:
        print(json.dumps(CASES[args.case](args.data, args.repeats)))
        return
    if args.analyse:
        analyse_benchmark(args.analyse, args.analyse_states, args.analyse_python)
        return
    if args.quick:
        args.sizes, args.repeats = [400, 10**4], 1
    script = os.path.abspath(__file__)
    print(f"load average at start: {load_average():.1f} on {os.cpu_count()} CPUs; medians of {args.repeats}\n")

    # -- compilation: an empty cache, then the filled one --
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = json.loads(subprocess.run([sys.executable, script, "--case", "compile", "--data", "-"],
                                         env=env, capture_output=True, text=True, check=True
                                         ).stdout.splitlines()[-1])
        warm = json.loads(subprocess.run([sys.executable, script, "--case", "compile", "--data", "-"],
                                         env=env, capture_output=True, text=True, check=True
                                         ).stdout.splitlines()[-1])
    print("### First call of the kernel in a fresh process\n")
    print(markdown_table(["Numba cache", "import ogahc_nx s", "first call s", "second call s"], [
        ["empty (compiles)", fmt_seconds(cold["import"]), fmt_seconds(cold["first"]), fmt_seconds(cold["second"])],
        ["filled (loads)", fmt_seconds(warm["import"]), fmt_seconds(warm["first"]), fmt_seconds(warm["second"])],
    ]))
    print()

    rows, online_rows = [], []
    with tempfile.TemporaryDirectory() as folder:
        for n in args.sizes:
            make = write_instance if n <= 2 * 10**5 else write_large_instance
            path, side, regions, gen = make(n, folder)
            print(f"{side * side:,} states, {regions} regions: instance in {gen:.1f} s",
                  file=sys.stderr, flush=True)
            common = ["--data", path, "--repeats", args.repeats]
            nb = run_case(script, ["--case", "graph", "--engine", "numba", *common])
            py = None if args.no_python else run_case(script, ["--case", "graph", "--engine", "python", *common])
            kern = run_case(script, ["--case", "kernel", *common])
            arr = run_case(script, ["--case", "arrays", *common])
            ig = run_case(script, ["--case", "igraph", *common])
            gr = None if args.no_greedy else run_case(script, ["--case", "greedy", *common],
                                                      timeout=args.greedy_budget)
            t_nb, t_ig = nb["seconds"], ig["seconds"]
            rows.append([
                f"{side * side:,}", f"{nb['edges']:,}", fmt_seconds(t_nb),
                "–" if py is None else fmt_seconds(py["seconds"]),
                "–" if py is None else fmt_ratio(py["seconds"] / t_nb),
                fmt_seconds(kern["seconds"]), fmt_seconds(arr["seconds"]), fmt_seconds(t_ig),
                fmt_ratio(t_nb / t_ig), fmt_ratio(kern["seconds"] / t_ig), fmt_ratio(arr["seconds"] / t_ig),
                "–" if args.no_greedy else (fmt_seconds(args.greedy_budget, lower_bound=True) if gr is None
                                            else fmt_seconds(gr["seconds"])),
                "–" if args.no_greedy else (fmt_ratio(args.greedy_budget / t_nb, lower_bound=True)
                                            if gr is None else fmt_ratio(gr["seconds"] / t_nb)),
                nb["clusters"], f"{nb['accordance']:.4f}", fmt_mib(nb["peak_bytes"]),
                fmt_mib(arr["peak_bytes"]), fmt_mib(ig["peak_bytes"]),
            ])
            if not args.no_online and side * side <= 2 * 10**5:
                on_nb = run_case(script, ["--case", "online", "--engine", "numba", *common])
                on_py = None if args.no_python else run_case(
                    script, ["--case", "online", "--engine", "python", *common])
                for rho in ("0", "2"):
                    a = on_nb[rho]
                    b = None if on_py is None else on_py[rho]
                    online_rows.append([f"{side * side:,}", rho, fmt_seconds(a["seconds"]),
                                        fmt_seconds(a["smooth_seconds"]),
                                        "–" if b is None else fmt_seconds(b["seconds"]),
                                        "–" if b is None else fmt_ratio(b["seconds"] / a["seconds"]),
                                        a["clusters"]])
    print("### Algorithm 1, ψ = -0.075\n")
    print(markdown_table(
        ["states", "edges", "numba s", "python s", "python / numba", "kernel s", "arrays s",
         "igraph s", "numba / igraph", "kernel / igraph", "arrays / igraph", "greedy s",
         "greedy / numba", "clusters", "acc", "numba peak MiB", "arrays peak MiB", "igraph peak MiB"],
        rows))
    print("\nnumba / python: `agglomerative_clustering(G, psi=-0.075, engine=...)` from the "
          "transition graph (weights read from the DiGraph); kernel: the kernel alone on the "
          "weights as arrays; arrays: `Agglomeration.from_transitions(array).run(psi=-0.075)`; "
          "igraph: fastgreedy on its prebuilt graph; greedy: NetworkX greedy modularity. "
          "Peak MiB: VmHWM of the case's whole process.\n")
    if online_rows:
        print("### One OGAHC update of 500 transitions (previous partition as constraint; SMOOTH's weights included)\n")
        print(markdown_table(["states", "rho", "numba s", "of which SMOOTH s", "python s",
                              "python / numba", "clusters"], online_rows))


if __name__ == "__main__":
    main()
