"""Benchmark: OGAHC online updates (Algorithm 2) against one offline clustering.

Part 1 — the paper's online setting on one 20x20 cluster-grid MDP: 30,000 ε-greedy
transitions (ε_decay = 0), re-clustering every 500 steps (60 updates), for ρ in {0, 1, 10};
total seconds and the median update, next to one offline clustering of the same
30,000 transitions (the peer). Target: each 60-update run under 2 s.

Part 2 — one update on a 10^5-state cluster grid (every state-action pair tried once, plus
a consistency constraint from a previous partition), split as OGAHC.update does it into
smoothing (the weights of SMOOTH(G, rho)), constraint building and clustering, so the
slow part is visible.

Part 3 (``--history``, run alone) — the update history: a 100x100 cluster grid (10^4
states, every state-action pair in the first update, then 99 updates of 1 % more); the memory the history takes and the time, peak memory
and size of ``save`` / ``load``, next to the same partitions stored as before (one list
of frozensets per update, and a state file with every partition written out in full).

    python benchmarks/bench_online.py [--repeats 3] [--big-size 317] [--quick]
    python benchmarks/bench_online.py --history [--history-size 100] [--updates 100]
"""
import argparse
import os
import statistics
import tempfile
import time
import tracemalloc

import numpy as np

import ogahc_nx as ox
from _common import fmt_mib, fmt_ratio, fmt_seconds, markdown_table, median_time
from ogahc_nx.envs import ClusterGridMDP, sample_trajectory
from ogahc_nx.envs.generators import cluster_grid, cluster_grid_transitions
from ogahc_nx.history import StateIndex
from ogahc_nx.online import _FORMAT, _encode_cluster, _node_counts
from ogahc_nx.persistence import read_checked_json, write_json_atomic
from ogahc_nx.smoothing import smoothed_weighted_edges


def online_run(transitions, actions, rho, every=500):
    clusterer = ox.OGAHC(rho=rho, actions=actions)
    for i in range(0, len(transitions), every):
        clusterer.update(transitions[i:i + every])
    return clusterer


def part1(repeats, n=30_000):
    mdp = ClusterGridMDP(20, 7, seed=0)
    transitions = mdp.decode_transitions(sample_trajectory(mdp, n, seed=0))
    states = mdp.states
    offline, _, P_off = median_time(lambda: ox.offline_clustering(transitions), repeats)
    rows = []
    for rho in (0, 1, 10):
        total, _, clusterer = median_time(lambda: online_run(transitions, mdp.actions, rho), repeats)
        per_update = statistics.median(r.seconds for r in clusterer.history)
        acc = ox.accordance(clusterer.partition, mdp.ground_truth, nodes=states, missing="cluster")
        rows.append([f"OGAHC rho={rho}", len(clusterer.history), fmt_seconds(total),
                     f"{per_update * 1000:.1f} ms", fmt_ratio(total / offline),
                     len(clusterer.partition), f"{acc:.3f}", "yes" if total < 2 else "no"])
    acc = ox.accordance(P_off, mdp.ground_truth, nodes=states, missing="cluster")
    rows.append([f"offline (all {n:,})", 1, fmt_seconds(offline), f"{offline * 1000:.1f} ms",
                 fmt_ratio(1.0), len(P_off), f"{acc:.3f}", ""])
    print(f"\n20x20 cluster grid (7 regions), {n:,} transitions, update every 500 steps; "
          f"medians of {repeats}\n")
    print(markdown_table(["run", "updates", "total", "median update", "vs offline",
                          "clusters", "accordance (final)", "< 2 s"], rows))


def part2(size, repeats):
    n_regions = max(7, size * size // 57)
    Gc, truth = cluster_grid(size, n_regions, seed=0)
    G = ox.transition_graph(cluster_grid_transitions(Gc, states="index"))
    # An earlier partition to constrain against: the clustering of the raw graph.
    previous = ox.agglomerative_clustering(G, psi=-0.075)
    timings = {}
    for rho in (0, 2):  # every (s, a) was tried once: rho = 2 smooths all of them
        # The steps of OGAHC.update: the weights of SMOOTH(G, rho), the constraint of the
        # previous partition, Algorithm 1 on those weights.
        t_smooth, _, edges = median_time(
            lambda: list(smoothed_weighted_edges(G, rho, _node_counts(G), "off_policy", neighbors="hops")),
            repeats)
        t_constraint, _, C = median_time(lambda: ox.PartitionConstraint(previous), repeats)
        t_cluster, _, P = median_time(
            # The Python engine: bench_engine.py compares it with the compiled kernel.
            lambda: ox.Agglomeration.from_weighted_edges(G, edges, constraints=C).run(psi=-0.075, engine="python"),
            repeats)
        timings[rho] = (t_smooth, t_constraint, t_cluster, len(P))
    rows = []
    for rho, (s, c, k, n_p) in timings.items():
        total = s + c + k
        rows.append([rho, fmt_seconds(s), fmt_seconds(c), fmt_seconds(k), fmt_seconds(total),
                     f"{100 * max(s, c, k) / total:.0f}% in "
                     + ("smoothing" if s >= max(c, k) else "constraints" if c >= k else "clustering"),
                     n_p])
    print(f"\nOne update on a {size}x{size} cluster grid ({G.number_of_nodes():,} states, "
          f"{G.number_of_edges():,} edges, {n_regions} regions; integer states, so SMOOTH uses "
          f"hop neighbours); medians of {repeats}\n")
    print(markdown_table(["rho", "smooth", "constraint", "cluster", "total", "slowest part",
                          "clusters"], rows))


def traced(fn):
    """``(result, seconds, bytes still allocated, peak bytes)`` of ``fn()`` under tracemalloc."""
    tracemalloc.start()
    start = time.perf_counter()
    result = fn()
    seconds = time.perf_counter() - start
    current, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return result, seconds, current, peak


def save_as_before(clusterer, path):
    """The state file as written before the compact history: every partition in full."""
    from ogahc_nx.persistence import encode_value, graph_to_json
    payload = {
        "params": {"criterion": clusterer.criterion, "weights": clusterer.weights, "psi": clusterer.psi,
                   "rho": clusterer.rho, "every": clusterer.every, "neighbors": clusterer.neighbors,
                   "actions": None},
        "graph": graph_to_json(clusterer.graph),
        "n_transitions": clusterer.n_transitions,
        "partition": [_encode_cluster(c) for c in clusterer.partition],
        "history": [[r.n_transitions, [_encode_cluster(c) for c in r.partition], r.seconds]
                    for r in clusterer.history],
        "pending": [],
    }
    write_json_atomic(path, payload, kind=_FORMAT)


def mib(b):
    return f"{b / 2**20:.2f} MiB"


def part3(size, n_updates, repeats):
    Gc, _ = cluster_grid(size, max(7, size * size // 57), seed=0)
    T = cluster_grid_transitions(Gc, states="index")  # every (s, a) once
    rng = np.random.default_rng(0)
    clusterer = ox.OGAHC(rho=1)
    start = time.perf_counter()
    clusterer.update(T)  # all states at once, then more of the same transitions
    for _ in range(n_updates - 1):
        clusterer.update(T[rng.integers(len(T), size=max(1, len(T) // 100))])
    run = time.perf_counter() - start
    partitions = [r.partition for r in clusterer.history]
    index = StateIndex(clusterer._index.states)

    def compact():
        out = []
        for r, P in zip(clusterer.history, partitions):
            out.append(index.record(r.n_transitions, P, r.seconds, out[-1] if out else None))
        return out

    def eager():  # one new frozenset per cluster and update, as each update creates them
        return [ox.UpdateRecord(r.n_transitions, [frozenset(list(c)) for c in P], r.seconds)
                for r, P in zip(clusterer.history, partitions)]

    _, _, mem_compact, _ = traced(compact)
    _, _, mem_eager, _ = traced(eager)
    rows = [["history in memory", mib(mem_eager), mib(mem_compact), fmt_ratio(mem_eager / mem_compact)]]
    with tempfile.TemporaryDirectory() as d:
        new, old = os.path.join(d, "new.json"), os.path.join(d, "old.json")
        cases = {"save": (lambda: save_as_before(clusterer, old), lambda: clusterer.save(new)),
                 "load (checked)": (lambda: ox.OGAHC.load(old), lambda: ox.OGAHC.load(new))}
        for name, (before, now) in cases.items():
            t_old, t_new = median_time(before, repeats)[0], median_time(now, repeats)[0]
            rows.append([f"{name}: seconds", fmt_seconds(t_old), fmt_seconds(t_new), fmt_ratio(t_old / t_new)])
            p_old, p_new = traced(before)[3], traced(now)[3]
            rows.append([f"{name}: peak traced memory", mib(p_old), mib(p_new), fmt_ratio(p_old / p_new)])
            if name == "save":
                s_old, s_new = os.path.getsize(old), os.path.getsize(new)
                rows.append(["state file size", mib(s_old), mib(s_new), fmt_ratio(s_old / s_new)])
        assert ox.OGAHC.load(new).history == ox.OGAHC.load(old).history == clusterer.history
        # The state of OGAHC(history=10) after the same updates: the same, with the last 10 records.
        bounded = ox.OGAHC.load(new)
        bounded.history, bounded.history_limit = bounded.history[-10:], 10
        path = os.path.join(d, "bounded.json")
        t_b = median_time(lambda: bounded.save(path), repeats)[0]
        rows.append(["history=10: save seconds / file size", "",
                     f"{fmt_seconds(t_b)} / {mib(os.path.getsize(path))}", ""])
    print(f"\nHistory of {clusterer.n_updates} updates on a {size}x{size} cluster grid "
          f"({clusterer.graph.number_of_nodes():,} states, {clusterer.n_transitions:,} transitions, "
          f"{len(clusterer.partition)} clusters at the end; the run took {run:.0f} s); "
          "memory by tracemalloc\n")
    print(markdown_table(["measure", "before (full partitions)", "now (label arrays)", "ratio"], rows))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--big-size", type=int, default=317, help="side of the big grid (317 -> 10^5 states)")
    parser.add_argument("--quick", action="store_true", help="small sizes, one repeat")
    parser.add_argument("--history", action="store_true", help="only part 3: the update history")
    parser.add_argument("--history-size", type=int, default=100, help="side of the grid of part 3")
    parser.add_argument("--updates", type=int, default=100, help="updates in part 3")
    args = parser.parse_args(argv)
    repeats = 1 if args.quick else args.repeats
    start = time.perf_counter()
    if args.history:
        part3(args.history_size, args.updates, repeats)
        print(f"\n(total benchmark time {time.perf_counter() - start:.0f} s)")
        return
    part1(repeats, n=6000 if args.quick else 30_000)
    part2(60 if args.quick else args.big_size, 1 if args.quick else min(repeats, 3))
    print(f"\n(total benchmark time {time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
