"""Community methods next to OGAHC's partition: clusters, ARI and run time per graph.

Runs :func:`ogahc_nx.compare_partitions` with every method of
:data:`ogahc_nx.partition_baselines.PARTITION_METHODS` ("leiden" needs the ``leiden``
extra) against ``agglomerative_clustering(G, psi=-0.075)`` on:

* Towers of Hanoi with 3 and 4 discs: every legal move tried once (the truth: level k
  of its hierarchy has 3^k clusters, by the pegs of the k largest discs, k < discs; the
  ARI is taken at the best-matching level);
* open grids 10 x 10, 30 x 30, 60 x 60: every 4-neighbour move tried once, no walls
  (the truth: one cluster);
* the four-room maze (``ogahc_nx.envs.FourRoomMaze``): each of the four actions tried
  once in every floor cell, moves into walls included (self-loops; the community
  methods drop them); the truth: its ``ground_truth`` rooms.

``seconds`` is the median of 3 runs of the method alone (the undirected input graph is
built once per graph). Run from the repository root::

    python benchmarks/bench_partition_baselines.py
"""
import itertools
import statistics
import sys

import ogahc_nx as ox
from ogahc_nx.envs import FourRoomMaze
from ogahc_nx.partition_baselines import PARTITION_METHODS

GRID_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))


def hanoi(n_discs):
    """Moves of Towers of Hanoi; a state gives the peg of each disc, smallest first."""
    moves = []
    for state in itertools.product(range(3), repeat=n_discs):
        tops = {p: min((d for d in range(n_discs) if state[d] == p), default=n_discs)
                for p in range(3)}
        for i, j in itertools.permutations(range(3), 2):
            if tops[i] < tops[j]:
                nxt = list(state)
                nxt[tops[i]] = j
                moves.append((state, (i, j), tuple(nxt)))
    G = ox.transition_graph(moves)
    # level k: 3^k clusters by the pegs of the k largest discs
    levels = []
    for k in range(1, n_discs):
        clusters = {}
        for s in G:
            clusters.setdefault(s[n_discs - k:], set()).add(s)
        levels.append(list(clusters.values()))
    return G, levels


def open_grid(n):
    cells = {(r, c) for r in range(n) for c in range(n)}
    moves = [((r, c), a, (r + dr, c + dc)) for r, c in sorted(cells)
             for a, (dr, dc) in enumerate(GRID_MOVES) if (r + dr, c + dc) in cells]
    return ox.transition_graph(moves), [[cells]]


def four_room():
    maze = FourRoomMaze()
    moves = [(maze.floor[s], a, maze.floor[t]) for s in range(maze.n_states)
             for a, t in enumerate(maze.next_state[s])]
    return ox.transition_graph(moves), [maze.ground_truth]


def best_ari(partition, levels):
    """``(ARI, number of clusters of the level)`` at the best-matching level of the truth."""
    return max((ox.adjusted_rand_index(partition, level), len(level)) for level in levels)


def main():
    try:
        import leidenalg  # noqa: F401
        methods = PARTITION_METHODS
    except ImportError:
        methods = tuple(m for m in PARTITION_METHODS if m != "leiden")
    cases = [("hanoi 3", hanoi(3)), ("hanoi 4", hanoi(4)), ("grid 10x10", open_grid(10)),
             ("grid 30x30", open_grid(30)), ("grid 60x60", open_grid(60)),
             ("four-room maze", four_room())]
    print("| graph | states | method | clusters | ARI vs truth (level) | ARI vs ψ=−0.075 "
          "| boundary (shared with ψ) | seconds |")
    print("|---|---|---|---|---|---|---|---|")
    for name, (G, truth) in cases:
        ours = ox.agglomerative_clustering(G, psi=-0.075)
        ari, level = best_ari(ours, truth)
        print(f"| {name} | {len(G)} | ψ = −0.075 | {len(ours)} | {ari:.2f} ({level}) | 1.00 "
              "| — | — |")
        runs = [ox.compare_partitions(G, ours, methods=methods) for _ in range(3)]
        for k, row in enumerate(runs[0]):
            assert all(r[k].partition == row.partition for r in runs)  # deterministic
            seconds = statistics.median(r[k].seconds for r in runs)
            ari, level = best_ari(row.partition, truth)
            print(f"| {name} | {len(G)} | {row.method} | {row.n_clusters} | {ari:.2f} ({level}) "
                  f"| {row.ari:.2f} | {row.n_boundary} ({row.n_shared}) | {seconds:.4f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
