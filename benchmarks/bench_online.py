"""Benchmark: OGAHC online updates (Algorithm 2) against one offline clustering.

Part 1 — the paper's online setting on one 20x20 cluster-grid MDP: 30,000 ε-greedy
transitions (ε_decay = 0), re-clustering every 500 steps (60 updates), for ρ in {0, 1, 10};
total seconds and the median update, next to one offline clustering of the same
30,000 transitions (the peer). Target: each 60-update run under 2 s.

Part 2 — one update on a 10^5-state cluster grid (every state-action pair tried once, plus
a consistency constraint from a previous partition), split as OGAHC.update does it into
smoothing (the weights of SMOOTH(G, rho)), constraint building and clustering, so the
slow part is visible.

    python benchmarks/bench_online.py [--repeats 3] [--big-size 317] [--quick]
"""
import argparse
import statistics
import time

import ogahc_nx as ox
from _common import fmt_ratio, fmt_seconds, markdown_table, median_time
from ogahc_nx.envs import ClusterGridMDP, sample_trajectory
from ogahc_nx.envs.generators import cluster_grid, cluster_grid_transitions
from ogahc_nx.online import _node_counts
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
            lambda: ox.Agglomeration.from_weighted_edges(G, edges, constraints=C).run(psi=-0.075),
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--big-size", type=int, default=317, help="side of the big grid (317 -> 10^5 states)")
    parser.add_argument("--quick", action="store_true", help="small sizes, one repeat")
    args = parser.parse_args(argv)
    repeats = 1 if args.quick else args.repeats
    start = time.perf_counter()
    part1(repeats, n=6000 if args.quick else 30_000)
    part2(60 if args.quick else args.big_size, 1 if args.quick else min(repeats, 3))
    print(f"\n(total benchmark time {time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
