"""Clustering quality on graph families with a known structure, side by side with peers.

The families are those of ``ogahc_nx.envs.graph_families`` (Towers of Hanoi, rooms with
doors, wings of rooms, open grids, random walks on a torus, a ring of cliques with slipping
actions, a random walk on a planted partition, the paper's cluster-grid MDPs with and
without noise, the four-room maze, FrozenLake), at one or two sizes each. Every method
runs on the same sample transition graph:

* ``psi=-0.075``: ``ox.agglomerative_clustering(G, psi=-0.075)``, the paper's threshold;
* ``auto``: ``ox.agglomerative_clustering(G, psi="auto")``;
* ``auto+refine``: ``ox.agglomerative_clustering(G, psi="auto", refine=True)``;
* ``louvain``, ``greedy_modularity``: ``networkx.community`` on the undirected graph
  ``H`` with weight w(u, v) + w(v, u) of the off-policy weights, self-loops left out (as in
  ``bench_clustering.py``), Louvain with ``seed=0``;
* ``leiden``: ``leidenalg.find_partition(..., ModularityVertexPartition, seed=0)`` on the
  same ``H`` as an igraph graph (needs ``leidenalg`` and ``igraph``);
* ``betweenness``: the maxima of ``ox.betweenness_bottlenecks(G, radius=3)`` (hop counts;
  sampled from 300 sources on graphs of more than 1,000 states, ``seed=0``): boundary
  states only, no partition.

A method that is not available (``psi="auto"`` and ``refine_partition`` before they exist,
Leiden without ``leidenalg``) gets a row with ``n/a`` and the reason below the table.

Columns: ``clusters`` (for betweenness: the number of maxima), ``ARI`` (the adjusted Rand
index at the best-matching level of the truth, ``ogahc_nx.envs.score_partition``),
``level k`` (that level's number of clusters), boundary ``P`` / ``R`` (the result's
boundary states against the true level's, a match within one hop; for betweenness at the
level where its F1 is best, ``score_boundary_states``), ``target`` (ARI >= 0.9 on a
structured family, at most 2 clusters on a structureless one, ``-`` when the truth is
unknown), ``s`` (seconds of one run, excluding building ``H``).

Run from the repository root::

    python benchmarks/bench_quality.py --quick     # small sizes, about a minute
    python benchmarks/bench_quality.py             # the full suite, a few minutes
    python benchmarks/bench_quality.py --out results --methods psi=-0.075 louvain
"""
import argparse
import csv
import functools
import math
import os
import time

import networkx as nx

import ogahc_nx as ox
from ogahc_nx import envs
from _common import load_average, markdown_table
from bench_clustering import undirected_weighted

#: (generator, keyword arguments) of the full suite: one or two sizes per family.
FULL = [
    (envs.towers_of_hanoi, {"n_discs": 3}),
    (envs.towers_of_hanoi, {"n_discs": 5}),
    (envs.rooms_with_doors, {"n_rows": 2, "n_cols": 2, "side": 10}),
    (envs.rooms_with_doors, {"n_rows": 3, "n_cols": 3, "side": 8}),
    (envs.hierarchical_rooms, {"n_wings": 3, "n_rows": 2, "n_cols": 2, "side": 7}),
    (envs.open_grid, {"n_rows": 10}),
    (envs.open_grid, {"n_rows": 30}),
    (envs.open_grid, {"n_rows": 60}),
    (envs.torus_walk, {"side": 20, "n_steps": 2000, "seed": 0}),
    (envs.torus_walk, {"side": 20, "n_steps": 30000, "seed": 0}),
    (envs.ring_of_cliques, {"n_cliques": 6, "clique_size": 8, "seed": 0}),
    (envs.ring_of_cliques, {"n_cliques": 12, "clique_size": 10, "seed": 0}),
    (envs.planted_partition_walk, {"n_blocks": 4, "block_size": 25, "seed": 0}),
    (envs.planted_partition_walk, {"n_blocks": 8, "block_size": 40, "p_in": 0.2, "p_out": 0.004,
                                   "n_steps": 50000, "seed": 0}),
    (envs.cluster_grid_walk, {"chi": 0.0, "seed": 0}),
    (envs.cluster_grid_walk, {"chi": 0.2, "seed": 0}),
    (envs.four_room_walk, {"n_steps": 30000, "seed": 0}),
    (envs.frozen_lake, {"map_name": "8x8"}),
]

#: The small suite of ``--quick``: one size per family.
QUICK = [
    (envs.towers_of_hanoi, {"n_discs": 3}),
    (envs.rooms_with_doors, {"n_rows": 2, "n_cols": 2, "side": 6}),
    (envs.hierarchical_rooms, {"n_wings": 2, "n_rows": 2, "n_cols": 2, "side": 5}),
    (envs.open_grid, {"n_rows": 10}),
    (envs.torus_walk, {"side": 10, "n_steps": 1000, "seed": 0}),
    (envs.ring_of_cliques, {"n_cliques": 6, "clique_size": 8, "seed": 0}),
    (envs.planted_partition_walk, {"n_blocks": 4, "block_size": 25, "seed": 0}),
    (envs.cluster_grid_walk, {"chi": 0.0, "seed": 0}),
    (envs.cluster_grid_walk, {"chi": 0.2, "seed": 0}),
    (envs.four_room_walk, {"n_steps": 30000, "seed": 0}),
    (envs.frozen_lake, {"map_name": "8x8"}),
]

BETWEENNESS_EXACT_LIMIT = 1000  # states; above it, sampled from BETWEENNESS_SOURCES
BETWEENNESS_SOURCES = 300


class Unavailable(Exception):
    """The method cannot run here (a missing function or package)."""


# -- the methods: G (and the undirected H) -> partition, or boundary states -----------------
def undirected(G):
    """``H`` of the networkx methods: every state of G, weights w(u, v) + w(v, u)."""
    H = nx.Graph()
    H.add_nodes_from(G)
    H.add_weighted_edges_from((u, v, w) for (u, v), w in undirected_weighted(G).items())
    return H


def paper_psi(G, H):
    return ox.agglomerative_clustering(G, psi=-0.075)


def auto(G, H):
    try:
        return ox.agglomerative_clustering(G, psi="auto")
    except (ValueError, TypeError) as err:  # psi="auto" not implemented yet
        raise Unavailable(f'psi="auto": {err}') from err


def auto_refine(G, H):
    return ox.agglomerative_clustering(G, psi="auto", refine=True)


def louvain(G, H):
    return nx.community.louvain_communities(H, weight="weight", seed=0)


def greedy_modularity(G, H):
    return nx.community.greedy_modularity_communities(H, weight="weight")


@functools.cache
def _leiden_modules():
    """``(igraph, leidenalg)``, imported once (outside the timed runs, see ``main``)."""
    try:
        import igraph
        import leidenalg
    except ImportError as err:
        raise Unavailable(f"leiden needs leidenalg and igraph ({err})") from err
    return igraph, leidenalg


def leiden(G, H):
    igraph, leidenalg = _leiden_modules()
    nodes = list(H)
    index = {v: i for i, v in enumerate(nodes)}
    edges = [(index[u], index[v]) for u, v in H.edges]
    g = igraph.Graph(n=len(nodes), edges=edges)
    g.es["weight"] = [w for _, _, w in H.edges(data="weight")]
    found = leidenalg.find_partition(g, leidenalg.ModularityVertexPartition, weights="weight",
                                     seed=0)
    return [frozenset(nodes[i] for i in members) for members in found]


def betweenness(G, H):
    k = None if len(G) <= BETWEENNESS_EXACT_LIMIT else BETWEENNESS_SOURCES
    return [m.state for m in ox.betweenness_bottlenecks(G, radius=3, k=k, seed=0)]


#: name -> (function, returns a partition?)
METHODS = {
    "psi=-0.075": (paper_psi, True),
    "auto": (auto, True),
    "auto+refine": (auto_refine, True),
    "louvain": (louvain, True),
    "leiden": (leiden, True),
    "greedy_modularity": (greedy_modularity, True),
    "betweenness": (betweenness, False),
}

COLUMNS = ["family", "states", "method", "clusters", "ARI", "level k", "P", "R", "target", "s"]


def run_method(family, H, name):
    """One row of the table as a dict (``None`` values where a column does not apply)."""
    fn, is_partition = METHODS[name]
    row = {"family": family.name, "states": len(family.G), "method": name}
    start = time.perf_counter()
    try:
        result = fn(family.G, H)
    except Unavailable as err:
        return {**row, "unavailable": str(err)}
    seconds = time.perf_counter() - start
    if is_partition:
        score = envs.score_partition(family, result)
        clusters = score.n_clusters
    else:
        score = envs.score_boundary_states(family, result)
        clusters = len(result)
    level = None if score.level is None else len(family.levels[score.level])
    return {**row, "clusters": clusters, "ARI": score.ari, "level k": level,
            "P": score.precision, "R": score.recall, "target": score.target_met, "s": seconds}


def _cell(column, value, row):
    if "unavailable" in row and column not in ("family", "states", "method"):
        return "n/a"
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if column == "target":
        return "yes" if value else "**no**"
    if column == "s":
        return f"{value:.3g}"
    if isinstance(value, float):
        return f"{value:.3f}" if column == "ARI" else f"{value:.2f}"
    return str(value)


def table(rows):
    cells = [[_cell(c, r.get(c), r) for c in COLUMNS] for r in rows]
    return markdown_table(COLUMNS, cells, align="lrl" + "r" * (len(COLUMNS) - 3))


def grid(rows):
    """One row per family, one column per method: ``clusters / ARI`` (clusters alone for a
    family without levels), ``**`` marking a missed target."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    out = []
    for fam in dict.fromkeys(r["family"] for r in rows):
        mine = {r["method"]: r for r in rows if r["family"] == fam}
        first = next(iter(mine.values()))
        line = [fam, str(first["states"])]
        for name in methods:
            r = mine.get(name)
            if r is None or "unavailable" in r:
                line.append("n/a")
                continue
            text = str(r["clusters"])
            if r["level k"] is not None and not math.isnan(r["ARI"]):
                text += f" / {r['ARI']:.2f}"
            line.append(f"**{text}**" if r["target"] is False else text)
        out.append(line)
    return markdown_table(["family", "states"] + methods, out)


def summary(rows):
    """One row per method: mean ARI and targets met over the structured families, and how
    many structureless families got at most 2 clusters."""
    out = []
    for name in dict.fromkeys(r["method"] for r in rows):
        mine = [r for r in rows if r["method"] == name and "unavailable" not in r]
        if not mine or not METHODS[name][1]:
            continue
        aris = [r["ARI"] for r in mine if not math.isnan(r["ARI"])]
        structured = [r for r in mine if r["level k"] is not None]
        flat = [r for r in mine if r["level k"] is None and r["target"] is not None]
        louvain = {r["family"]: r["ARI"] for r in rows
                   if r["method"] == "louvain" and "unavailable" not in r}
        gaps = [louvain[r["family"]] - r["ARI"] for r in structured
                if r["family"] in louvain and not math.isnan(r["ARI"])]
        worst = max(gaps, default=float("nan"))
        out.append([name, f"{sum(aris) / len(aris):.3f}" if aris else "–",
                    f"{sum(bool(r['target']) for r in structured)} / {len(structured)}",
                    f"{sum(bool(r['target']) for r in flat)} / {len(flat)}",
                    "–" if math.isnan(worst) else f"{worst:+.3f}"])
    headers = ["method", "mean ARI (structured)", "ARI >= 0.9", "<= 2 clusters (structureless)",
               "most below Louvain"]
    return markdown_table(headers, out)


def write(rows, folder):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "bench_quality.md"), "w", encoding="utf-8") as f:
        f.write(grid(rows) + "\n\n" + summary(rows) + "\n\n" + table(rows) + "\n")
    with open(os.path.join(folder, "bench_quality.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS + ["unavailable"], extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


class _NoBar:
    """Stands in for a tqdm bar when tqdm is not installed."""

    def update(self, n=1):
        pass

    def set_description(self, text):
        pass

    def close(self):
        pass


def _progress(total):
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, unit="run", leave=False)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one small size per family")
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=list(METHODS),
                        help="methods to run (default: all)")
    parser.add_argument("--out", default=None,
                        help="write bench_quality.md and bench_quality.csv into this folder")
    args = parser.parse_args(argv)

    suite = QUICK if args.quick else FULL
    print(f"bench_quality: {len(suite)} graphs x {len(args.methods)} methods, "
          f"load average {load_average():.1f}")
    if "leiden" in args.methods:
        try:
            _leiden_modules()  # the import is not part of the first graph's time
        except Unavailable:
            pass
    rows = []
    bar = _progress(len(suite) * len(args.methods))
    for make, kwargs in suite:
        family = make(**kwargs)
        H = undirected(family.G)
        for name in args.methods:
            bar.set_description(f"{family.name} {name}")
            rows.append(run_method(family, H, name))
            bar.update()
    bar.close()
    print(table(rows))
    print()
    print(grid(rows))
    print()
    print(summary(rows))
    missing = {r["method"]: r["unavailable"] for r in rows if "unavailable" in r}
    for name, reason in missing.items():
        print(f"n/a {name}: {reason}")
    if args.out:
        write(rows, args.out)
        print(f"wrote {os.path.join(args.out, 'bench_quality.md')} and bench_quality.csv")


if __name__ == "__main__":
    main()
