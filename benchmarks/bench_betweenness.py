"""Exact against sampled betweenness bottlenecks on a grid world with rooms.

A ``size`` x ``size`` four-neighbour grid is split into 3 x 3 rooms by two wall rows and
two wall columns, each wall segment between neighbouring rooms pierced by one door cell
(12 doors). Every cell tries each of the four moves once (bumping into a wall stays put),
so the transition graph has about ``size**2`` states.

For betweenness maxima (exact, and sampled from ``k`` sources) and for the boundary of
``ogahc_nx.agglomerative_clustering(G, n_clusters=9)`` the table reports the time, its
ratio to exact betweenness, how many states were found, and precision/recall against the
true doors, counting a state within ``--tolerance`` hops of a door as a match
(betweenness peaks on the two cells flanking a one-cell door, hence the default of 1).
``recall@24`` is the recall of the 24 best maxima, two per door.

With ``--backends`` the exact betweenness is also computed by other NetworkX backends
through NetworkX's dispatching (``betweenness_bottlenecks(G, backend=...)``), e.g.
``parallel`` (nx-parallel, the ``bench`` extra: one process per core) or ``cugraph``
(nx-cugraph on a GPU); each row's ratio is against plain NetworkX in the same run, and
"same maxima" says whether the backend found the same states.

Run from the repository root::

    python benchmarks/bench_betweenness.py               # size 100: about 10^4 states
    python benchmarks/bench_betweenness.py --size 40 --ks 50 200
    python benchmarks/bench_betweenness.py --size 60 --ks --backends parallel
"""
import argparse
import time

import numpy as np

import ogahc_nx as ox
from ogahc_nx.baselines import betweenness_bottlenecks, compare_bottlenecks

MOVES = np.array([(-1, 0), (1, 0), (0, -1), (0, 1)])


def rooms_grid(size):
    """``(G, doors, rooms)`` of a size x size grid with 3 x 3 rooms; states are r * size + c."""
    if size < 8:
        raise ValueError(f"size must be at least 8, got {size}")
    walls = [size // 3, 2 * size // 3]
    bounds = [0, walls[0], walls[1], size]
    centres = [(bounds[i] + (bounds[i + 1] if i == 2 else bounds[i + 1] - 1)) // 2 + (i > 0)
               for i in range(3)]
    free = np.ones((size, size), dtype=bool)
    free[walls, :] = False
    free[:, walls] = False
    doors = [(centres[i], w) for i in range(3) for w in walls]   # in the wall columns
    doors += [(w, centres[j]) for w in walls for j in range(3)]  # in the wall rows
    for r, c in doors:
        free[r, c] = True
    rows, cols = np.nonzero(free)
    moves = []
    for a, (dr, dc) in enumerate(MOVES):
        r2, c2 = rows + dr, cols + dc
        ok = (r2 >= 0) & (r2 < size) & (c2 >= 0) & (c2 < size)
        ok[ok] &= free[r2[ok], c2[ok]]
        r2, c2 = np.where(ok, r2, rows), np.where(ok, c2, cols)
        moves.append(np.column_stack([rows * size + cols, np.full(rows.size, a), r2 * size + c2]))
    G = ox.transition_graph(np.concatenate(moves))
    door_states = {r * size + c for r, c in doors}
    room_of = np.searchsorted(bounds[1:-1], np.arange(size), side="right")
    rooms = {}
    for r, c in zip(rows.tolist(), cols.tolist()):
        if r * size + c not in door_states:
            rooms.setdefault((room_of[r], room_of[c]), set()).add(r * size + c)
    return G, door_states, list(rooms.values())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=100)
    parser.add_argument("--ks", type=int, nargs="*", default=[100, 500])
    parser.add_argument("--radius", type=int, default=3,
                        help="neighbourhood radius of the maxima (1 keeps ripples in rooms)")
    parser.add_argument("--tolerance", type=int, default=1)
    parser.add_argument("--no-exact", action="store_true", help="skip exact betweenness")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--backends", nargs="*", default=[],
                        help="NetworkX backends to time on the exact betweenness (e.g. parallel)")
    args = parser.parse_args(argv)

    G, doors, rooms = rooms_grid(args.size)
    print(f"grid {args.size}x{args.size}: {len(G)} states, {G.number_of_edges()} edges, "
          f"{len(doors)} doors; radius={args.radius}, tolerance={args.tolerance}")
    rows = []
    exact_states = None
    runs = ([None] if not args.no_exact else []) + list(args.ks)
    for k in runs:
        t = time.perf_counter()
        found = betweenness_bottlenecks(G, k=k, seed=args.seed, radius=args.radius)
        seconds = time.perf_counter() - t
        states = [m.state for m in found]
        if k is None:
            exact_states = states
        _, s = compare_bottlenecks(G, rooms, found, ground_truth=doors, tolerance=args.tolerance)
        top = set(states[: 2 * len(doors)])  # a door usually has two flanking maxima
        _, s_top = compare_bottlenecks(G, rooms, {v: 1.0 for v in top}, ground_truth=doors,
                                       tolerance=args.tolerance)
        rows.append(("betweenness" if k is None else f"betweenness k={k}", seconds, len(states),
                     s["precision_betweenness"], s["recall_betweenness"],
                     s_top["recall_betweenness"]))
    try:
        cluster = ox.agglomerative_clustering
    except AttributeError:
        cluster = None
        print("ogahc_nx.agglomerative_clustering is not available: no OGAHC row")
    if cluster is not None:
        t = time.perf_counter()
        partition = cluster(G, n_clusters=len(rooms))
        seconds = time.perf_counter() - t
        _, s = compare_bottlenecks(G, partition, {}, ground_truth=doors, tolerance=args.tolerance)
        rows.append((f"agglomerative n_clusters={len(rooms)}", seconds, s["n_boundary"],
                     s["precision_boundary"], s["recall_boundary"], float("nan")))

    exact = rows[0][1] if not args.no_exact else float("nan")
    if args.backends and exact_states is None:
        exact_states = [m.state for m in betweenness_bottlenecks(G, radius=args.radius)]
    for backend in args.backends:
        t = time.perf_counter()
        try:
            found = betweenness_bottlenecks(G, seed=args.seed, radius=args.radius, backend=backend)
        except ImportError as err:
            print(f"backend {backend!r}: {err}")
            continue
        seconds = time.perf_counter() - t
        _, s = compare_bottlenecks(G, rooms, found, ground_truth=doors, tolerance=args.tolerance)
        same = [m.state for m in found] == exact_states
        rows.append((f"betweenness backend={backend}" + ("" if same else " (other maxima)"),
                     seconds, len(found), s["precision_betweenness"], s["recall_betweenness"],
                     float("nan")))
    header = ("method", "seconds", "/ exact", "found", "precision", "recall",
              f"recall@{2 * len(doors)}")
    print(f"{header[0]:<30} {header[1]:>9} {header[2]:>8} {header[3]:>6} {header[4]:>9} "
          f"{header[5]:>7} {header[6]:>9}")
    for name, seconds, n_found, precision, recall, recall_top in rows:
        print(f"{name:<30} {seconds:>9.2f} {seconds / exact:>8.3f} {n_found:>6} "
              f"{precision:>9.2f} {recall:>7.2f} {recall_top:>9.2f}")


if __name__ == "__main__":
    main()
