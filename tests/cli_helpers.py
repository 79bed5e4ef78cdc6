"""Helpers of the command-line tests: running ``ogahc-nx`` in-process, reading its tables."""
import csv
import json

from ogahc_nx.cli import main

__all__ = ["TABLES", "run_cli", "read_csv", "check_tables", "two_rooms", "write_grid_log"]

TABLES = ["partition.csv", "bottlenecks.csv", "betweenness.csv"]


def run_cli(argv, capsys):
    """``(exit code, stdout, stderr)`` of ``ogahc-nx argv``."""
    try:
        code = main(argv)
    except SystemExit as exit:  # argparse errors
        code = exit.code
    out, err = capsys.readouterr()
    return code, out, err


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def check_tables(out):
    """The tables agree with each other; return (partition rows, summary)."""
    partition = read_csv(out / "partition.csv")
    summary = json.loads((out / "summary.json").read_text())
    assert len(partition) == summary["counts"]["states"]
    state_cols = [c for c in partition[0] if c not in ("cluster", "row", "col")]
    key = lambda row: tuple(row[c] for c in state_cols)  # noqa: E731
    cluster_of = {key(r): int(r["cluster"]) for r in partition}
    assert len(set(cluster_of.values())) == summary["counts"]["clusters"]

    boundary = read_csv(out / "bottlenecks.csv")
    assert {key(r) for r in boundary} == set(boundary and {key(r) for r in boundary})
    assert len({key(r) for r in boundary}) == summary["counts"]["boundary_states"]
    for r in boundary:
        i, j, c = int(r["cluster_i"]), int(r["cluster_j"]), int(r["cluster"])
        assert i < j and c in (i, j) and cluster_of[key(r)] == c

    maxima = read_csv(out / "betweenness.csv")
    assert [int(r["rank"]) for r in maxima] == list(range(1, len(maxima) + 1))
    scores = [float(r["score"]) for r in maxima]
    assert scores == sorted(scores, reverse=True)
    on_boundary = {key(r) for r in boundary}
    for r in maxima:
        assert (r["is_boundary"] == "True") == (key(r) in on_boundary)
        assert (r["distance_to_boundary"] == "0") == (key(r) in on_boundary)
    assert summary["comparison"]["n_overlap"] == sum(r["is_boundary"] == "True" for r in maxima)
    return partition, summary


def two_rooms(side):
    """Two side x side rooms of grid cells, a wall column between them with one door."""
    cells = {(r, c) for r in range(side) for c in range(2 * side + 1) if c != side}
    return cells | {(side // 2, side)}


def write_grid_log(path, cells):
    """Every move of every cell once, as a CSV log ``x,y,action,next_x,next_y`` (a move
    into a wall stays)."""
    moves = [(-1, 0), (1, 0), (0, -1), (0, 1)]
    lines = ["x,y,action,next_x,next_y"]
    for (r, c) in sorted(cells):
        for a, (dr, dc) in enumerate(moves):
            t = (r + dr, c + dc) if (r + dr, c + dc) in cells else (r, c)
            lines.append(f"{r},{c},{a},{t[0]},{t[1]}")
    path.write_text("\n".join(lines) + "\n")
    return path
