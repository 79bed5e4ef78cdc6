"""The vectorised ingestion of integer arrays against a direct per-triple reference.

``transition_graph(array)`` counts the rows with NumPy and builds the graph's dicts from
arrays (``ogahc_nx._counts.export``). The result must be the graph the per-triple loop
builds from the sorted counts: the same nodes, edges and attribute dicts, each inserted
in the same order, with Python ints throughout.
"""
from collections import Counter

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx._counts import count_triples as _count_triples

INT64 = np.iinfo(np.int64)


def reference_graph(rows, actions=()):
    """The per-triple construction through NetworkX's public API.

    Distinct ``(s, a, s')`` are visited in sorted order when they fit in int64 (what the
    vectorised counting returns), else in order of first appearance (the ``Counter``
    path for unsigned values beyond int64).
    """
    counts = Counter((s, a, t) for s, a, *_, t in rows)
    items = counts.items()
    if all(INT64.min <= x <= INT64.max for key in counts for x in key):
        items = sorted(items)
    G = nx.DiGraph()
    G.graph["actions"] = set(actions)
    for (s, a, t), n in items:
        if s not in G:
            G.add_node(s, action_counts={})
        if t not in G:
            G.add_node(t, action_counts={})
        nc = G.nodes[s]["action_counts"]
        nc[a] = nc.get(a, 0) + n
        if G.has_edge(s, t):
            ec = G.edges[s, t]["action_counts"]
            ec[a] = ec.get(a, 0) + n
        else:
            G.add_edge(s, t, action_counts={a: n})
        G.graph["actions"].add(a)
    return G


def layout(G):
    """Everything whose order or type a caller could observe, as nested lists."""
    def typed(d):
        return [(k, type(k), v, type(v)) for k, v in d.items()]

    return {
        "nodes": [(v, type(v), typed(d["action_counts"]), list(d)) for v, d in G.nodes(data=True)],
        "succ": [(u, [(v, list(d), typed(d["action_counts"])) for v, d in nbrs.items()])
                 for u, nbrs in G.adj.items()],
        "pred": [(v, list(nbrs)) for v, nbrs in G.pred.items()],
        "actions": list(G.graph["actions"]),
        "graph": sorted(G.graph),
    }


def assert_same_graph(G, H):
    assert layout(G) == layout(H)
    for u, v in G.edges:  # one attribute dict per edge, shared by succ and pred
        assert G._succ[u][v] is G._pred[v][u]


rows_3 = st.lists(st.tuples(st.integers(-6, 40), st.integers(-3, 4), st.integers(-6, 40)),
                  min_size=1, max_size=150)


@settings(max_examples=150, deadline=None)
@given(rows_3, st.sampled_from(["int64", "int32", "int16", "uint64", "uint8", "fortran", "strided"]),
       st.booleans())
def test_array_ingestion_equals_reference(rows, layout_kind, four_columns):
    arr = np.array(rows, dtype=np.int64)
    if four_columns:
        arr = np.column_stack([arr[:, 0], arr[:, 1], np.arange(len(arr)) % 3 - 1, arr[:, 2]])
    if layout_kind in ("uint64", "uint8"):
        arr = arr - arr.min()  # non-negative
        rows = [tuple(r) for r in arr.tolist()]
        arr = arr.astype(layout_kind)
    elif layout_kind in ("int32", "int16"):
        arr = arr.astype(layout_kind)
    elif layout_kind == "fortran":
        arr = np.asfortranarray(arr)
    elif layout_kind == "strided":
        arr = np.repeat(arr, 2, axis=0)[::2]
    G = ox.transition_graph(arr)
    assert_same_graph(G, reference_graph(rows))
    # the sorted list of tuples takes the Counter path: the same graph again
    in_order = sorted(arr.tolist(), key=lambda r: (r[0], r[1], r[-1]))
    assert_same_graph(G, ox.transition_graph([tuple(r) for r in in_order]))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([-2**62, -5, 0, 7, 10**12, 2**62 - 1]),
                          st.sampled_from([-2**62, -1, 0, 3, 2**40]),
                          st.sampled_from([-2**62, -5, 0, 7, 10**12, 2**62 - 1])),
                min_size=1, max_size=40))
def test_array_ingestion_wide_ranges(rows):
    """Spans too large for one int64 key: the per-row ``np.unique`` path, same graph."""
    G = ox.transition_graph(np.array(rows, dtype=np.int64))
    assert_same_graph(G, reference_graph(rows))


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 2), st.integers(0, 5)), min_size=1, max_size=30),
       st.integers(0, 3))
def test_uint64_beyond_int64_counts_python_ints(rows, n_big):
    big = 2**64 - 1
    rows = [(big - s if i < n_big else s, a, t) for i, (s, a, t) in enumerate(rows)]
    G = ox.transition_graph(np.array(rows, dtype=np.uint64))
    assert_same_graph(G, reference_graph(rows))


def test_actions_declared_and_seen():
    arr = np.array([[2, 5, 1], [1, -1, 2], [2, 5, 1]])
    G = ox.transition_graph(arr, actions=[9, 5])
    H = reference_graph(arr.tolist(), actions=[9, 5])
    assert_same_graph(G, H)
    assert G.graph["actions"] == {9, 5, -1}


def test_add_transitions_array_into_empty_and_nonempty_graph():
    arr = np.array([[3, 0, 1], [1, 1, 3], [3, 0, 1], [0, 0, 0]])
    G = nx.DiGraph(name="log")
    assert ox.add_transitions(G, arr) == 4
    assert G.graph["name"] == "log"
    H = reference_graph(arr.tolist())
    H.graph["name"] = "log"
    assert_same_graph(G, H)
    assert [list(G.nodes), list(G.adj[3])] == [[0, 1, 3], [1]]
    # a second batch goes through the general per-triple update
    assert ox.add_transitions(G, arr[:2]) == 2
    assert G.edges[3, 1]["action_counts"] == {0: 3}
    assert G.nodes[1]["action_counts"] == {1: 2}


@pytest.mark.parametrize("shape", [(0, 3), (0, 4)])
def test_empty_arrays(shape):
    arr = np.zeros(shape, dtype=np.int64)
    with pytest.raises(ValueError, match="empty"):
        ox.transition_graph(arr)
    G = nx.DiGraph()
    assert ox.add_transitions(G, arr) == 0
    assert G.number_of_nodes() == 0 and G.graph["actions"] == set()
    triples, counts = _count_triples(arr)
    assert triples.shape == (0, 3) and counts.shape == (0,)


@settings(max_examples=60, deadline=None)
@given(rows_3)
def test_count_triples_sorted_distinct_and_exact(rows):
    arr = np.array(rows, dtype=np.int64)
    triples, counts = _count_triples(arr)
    expected = sorted(Counter(map(tuple, rows)).items())
    assert [tuple(t) for t in triples.tolist()] == [k for k, _ in expected]
    assert counts.tolist() == [n for _, n in expected]
    assert triples.dtype == np.int64 and counts.dtype == np.int64


# -- the file readers: read_transitions fills the graph from the coded triples -------------
def _counts_dict_graph(G, triples, weights, *, decode_state, decode_action):
    """The reader's former path: the decoded counts dict, then the per-triple loop."""
    from ogahc_nx.sample_graph import _fill_empty

    keys = zip(decode_state(triples[:, 0]), decode_action(triples[:, 1]), decode_state(triples[:, 2]))
    return _fill_empty(G, dict(zip(keys, weights.tolist())))


@settings(max_examples=40, deadline=None)
@given(st.data(), st.integers(1, 7), st.sampled_from(["csv", "jsonl", "npz"]))
def test_read_transitions_fills_the_graph_of_the_counts(tmp_path_factory, data, chunk_size, fmt):
    from unittest import mock

    import io_files
    from ogahc_nx.io import read_transitions

    kind = data.draw(st.sampled_from(["int", "str", "float", "wide"]))
    pick = {"int": st.integers(-5, 30), "str": st.sampled_from(["a", "b", "door", "x y"]),
            "float": st.sampled_from([0.5, -1.25, 3.0, 1e6]),
            "wide": st.sampled_from([2**70, -(2**65), 7, 0, 3])}[kind]
    if fmt == "npz" and kind in ("str", "wide"):
        kind, pick = "int", st.integers(-5, 30)
    actions = data.draw(st.sampled_from([st.integers(0, 3), st.sampled_from(["l", "r", "up"])]))
    rows = data.draw(st.lists(st.tuples(pick, actions, pick), min_size=1, max_size=60))
    folder = tmp_path_factory.mktemp("log")
    path = str(folder / f"log.{fmt}")
    write = {"csv": io_files.write_csv, "jsonl": io_files.write_jsonl, "npz": io_files.write_npz}[fmt]
    write(path, ["state", "action", "next_state"], rows)
    G = read_transitions(path, next_state="next_state", chunk_size=chunk_size)
    with mock.patch("ogahc_nx.io.transitions.fill_from_triples", _counts_dict_graph):
        H = read_transitions(path, next_state="next_state", chunk_size=chunk_size)
    assert_same_graph(G, H)


def test_read_transitions_tuple_states_fill_the_graph_of_the_counts(tmp_path):
    from unittest import mock

    from ogahc_nx.io import read_transitions

    rng = np.random.default_rng(3)
    s = rng.integers(-2, 3, (200, 2))
    path = str(tmp_path / "grid.npz")
    np.savez(path, state=s, action=rng.integers(0, 3, 200), next_state=np.roll(s, -1, axis=0))
    G = read_transitions(path, next_state="next_state", chunk_size=7)
    with mock.patch("ogahc_nx.io.transitions.fill_from_triples", _counts_dict_graph):
        H = read_transitions(path, next_state="next_state", chunk_size=7)
    assert_same_graph(G, H)
    assert all(type(v) is tuple for v in G)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.integers(-4, 9), st.integers(0, 3), st.integers(-4, 9)), min_size=1, max_size=60),
       st.lists(st.tuples(st.integers(-4, 9), st.integers(0, 3), st.integers(-4, 9)), min_size=1, max_size=60),
       st.booleans())
def test_unique_triples_merges_sorted_counts_with_new_rows(old, new, weighted):
    from ogahc_nx._counts import unique_triples

    head = sorted(Counter(old).items())
    w_new = [(i % 3) + 1 if weighted else 1 for i in range(len(new))]
    rows = np.array([k for k, _ in head] + new, dtype=np.int64)
    weights = np.array([n for _, n in head] + w_new)
    expected = Counter(dict(head))
    for key, w in zip(new, w_new):
        expected[key] += w
    for sorted_head in (0, len(head)):
        got_rows, got = unique_triples(rows, weights, sorted_head=sorted_head)
        assert [tuple(r) for r in got_rows.tolist()] == sorted(expected)
        assert got.tolist() == [expected[k] for k in sorted(expected)]
