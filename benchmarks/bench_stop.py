"""The cost of the automatic stop: ``psi="auto"`` against the paper's fixed psi, same run.

``psi="auto"`` builds the whole merge hierarchy and scores every level (one pass over the
merges); the fixed threshold stops early. The target of issue 20: at 10^5 states, auto
takes at most twice the time of psi = -0.075. Graphs: rooms with doors and an open grid
(every move of every cell tried once), about 10^5 states each, clustered from the
``nx.DiGraph`` with the default engine (the compiled kernel when Numba is installed).
The stops alternate in one process (and ``auto`` with ``refine=True``, for the cost of
refinement); medians of ``--repeats`` runs.

Run::

    python benchmarks/bench_stop.py            # ~10^5 states
    python benchmarks/bench_stop.py --quick    # ~10^4 states
"""
import argparse
import statistics
import time

import ogahc_nx as ox
from ogahc_nx.envs import open_grid, rooms_with_doors

from _common import fmt_ratio, fmt_seconds, load_average, markdown_table


def cases(quick):
    if quick:
        return [("rooms 4x4, side 24", rooms_with_doors(4, 4, 24)),
                ("open grid 100x100", open_grid(100))]
    return [("rooms 10x10, side 31", rooms_with_doors(10, 10, 31)),
            ("open grid 316x316", open_grid(316))]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="about 10^4 states")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"load average {load_average():.1f}")
    ox.agglomerative_clustering(open_grid(20).G, psi="auto")  # compile / load the kernel
    rows = []
    for name, family in cases(args.quick):
        G = family.G
        runs = {"fixed": {"psi": -0.075}, "auto": {"psi": "auto"},
                "refined": {"psi": "auto", "refine": True}}
        times = {key: [] for key in runs}
        clusters = {}
        for _ in range(args.repeats):
            for key, kwargs in runs.items():
                t = time.perf_counter()
                P = ox.agglomerative_clustering(G, **kwargs)
                times[key].append(time.perf_counter() - t)
                clusters[key] = len(P)
        med = {key: statistics.median(v) for key, v in times.items()}
        rows.append([name, f"{G.number_of_nodes():,}", fmt_seconds(med["fixed"]),
                     f"{clusters['fixed']:,}", fmt_seconds(med["auto"]), f"{clusters['auto']:,}",
                     fmt_ratio(med["auto"] / med["fixed"]), fmt_seconds(med["refined"]),
                     fmt_ratio(med["refined"] / med["fixed"])])
    print(markdown_table(["graph", "states", "psi=-0.075", "clusters", "psi=auto", "clusters",
                          "auto / fixed", "auto + refine", "refine / fixed"], rows))


if __name__ == "__main__":
    main()
