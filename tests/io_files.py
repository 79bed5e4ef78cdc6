"""Helpers of the tests of ogahc_nx.io: writing transition files, comparing graphs."""
import json
import sys

import numpy as np
import pytest

__all__ = ["triple_counts", "node_counts", "assert_same_graph", "write_csv", "write_jsonl", "write_parquet", "write_npz", "WRITERS", "random_walk", "random_episodes", "HEADER",
           "csv_reader"]


def triple_counts(G):
    """{(s, a, s'): N(s, a, s')} of a transition graph."""
    return {
        (s, a, t): n for s, t, ac in G.edges(data="action_counts") for a, n in ac.items()
    }


def node_counts(G):
    return {s: dict(ac) for s, ac in G.nodes(data="action_counts")}


def assert_same_graph(G, H):
    assert triple_counts(G) == triple_counts(H)
    assert node_counts(G) == node_counts(H)
    assert set(G) == set(H)
    assert G.graph["actions"] == H.graph["actions"]


def write_csv(path, header, rows, sep=","):
    with open(path, "w") as f:
        f.write(sep.join(header) + "\n")
        for row in rows:
            f.write(sep.join("" if v is None else str(v) for v in row) + "\n")
    return path


def write_jsonl(path, header, rows):
    with open(path, "w") as f:
        for row in rows:
            f.write(json.dumps(dict(zip(header, row))) + "\n")
    return path


def write_parquet(path, header, rows):
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols = list(zip(*rows)) if rows else [[] for _ in header]
    pq.write_table(pa.table({h: list(c) for h, c in zip(header, cols)}), path)
    return path


def write_npz(path, header, rows):
    cols = list(zip(*rows))
    np.savez(path, **{h: np.array(c) for h, c in zip(header, cols)})
    return path


WRITERS = {"csv": write_csv, "jsonl": write_jsonl, "parquet": write_parquet, "npz": write_npz}


def random_walk(n, seed, width=6):
    """Transitions of a random walk on a width x width grid (integer states)."""
    rng = np.random.default_rng(seed)
    moves = np.array([-width, 1, width, -1])
    s, rows = 0, []
    for a in rng.integers(0, 4, n).tolist():
        t = s + int(moves[a])
        if not 0 <= t < width * width or (a in (1, 3) and t // width != s // width):
            t = s
        rows.append((s, a, t))
        s = t
    return rows


def random_episodes(seed, n_episodes=6, max_len=9):
    """Episode rows (episode, state, action) and the transitions they make."""
    rng = np.random.default_rng(seed)
    rows, transitions = [], []
    for ep in range(n_episodes):
        length = int(rng.integers(1, max_len))
        states = rng.integers(0, 5, length).tolist()
        acts = rng.integers(0, 3, length).tolist()
        for t in range(length):
            rows.append((100 + ep, states[t], acts[t]))
            if t + 1 < length:
                transitions.append((states[t], acts[t], states[t + 1]))
    return rows, transitions


HEADER = ["state", "action", "next_state"]


@pytest.fixture(params=["pyarrow", "stdlib"])
def csv_reader(request, monkeypatch):
    """Run a test with pyarrow's CSV reader and with the standard library's (a fixture)."""
    if request.param == "stdlib":
        monkeypatch.setitem(sys.modules, "pyarrow", None)
        monkeypatch.setitem(sys.modules, "pyarrow.csv", None)
    return request.param
