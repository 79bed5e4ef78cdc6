"""The count model (``ogahc_nx._counts``): its counting, weights and CSR against the graph path."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx._counts import TransitionCounts, counts_of, model as _model, ranks
from ogahc_nx.weights import weighted_edges
from reference import random_transitions

SCHEMES = ["uniform", "on_policy", "off_policy"]


def graph_edges(T, scheme):
    """The graph path's ``(states, I, J, W)``: weighted_edges of transition_graph(T)."""
    G = ox.transition_graph(T)
    states = sorted(G)
    rank = {s: i for i, s in enumerate(states)}
    edges = sorted((rank[u], rank[v], w) for u, v, w in weighted_edges(G, scheme))
    return states, edges


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(SCHEMES), st.integers(1, 7),
       st.sampled_from([1, 3, 10**12]), st.booleans())
def test_edge_arrays_equal_the_graph_path(seed, scheme, n_actions, action_spread, lexsort):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 40))
    T = np.array(random_transitions(rng, n, n_actions=n_actions,
                                    n_transitions=int(rng.integers(1, 10 * n))), dtype=np.int64)
    T[:, 1] = T[:, 1] * action_spread - 5  # sparse (and negative) action ids take np.unique
    limit = _model._KEY_LIMIT
    try:
        if lexsort:  # the path for n**2 * n_actions beyond int64, on small inputs
            _model._KEY_LIMIT = 0
        m = TransitionCounts.from_array(T)
        states, (I, J, W) = m.states, m.weight_arrays(scheme)
    finally:
        _model._KEY_LIMIT = limit
    want_states, want = graph_edges(T, scheme)
    assert states == want_states
    got = list(zip(I.tolist(), J.tolist(), W.tolist()))
    assert got == sorted(got)  # edges come sorted by (s, s')
    assert [(i, j) for i, j, _ in got] == [(i, j) for i, j, _ in want]
    assert np.array([w for *_, w in got], dtype=np.float64).tobytes() == \
        np.array([w for *_, w in want], dtype=np.float64).tobytes()


def test_edge_arrays_take_unsigned_ids_that_fit_and_refuse_others():
    T = np.array([[0, 0, 1], [1, 0, 0], [1, 1, 1]], dtype=np.uint64)
    m = TransitionCounts.from_array(T)
    states, (I, J, W) = m.states, m.weight_arrays()
    assert states == [0, 1] and I.tolist() == [0, 1, 1] and J.tolist() == [1, 0, 1]
    T[0, 0] = np.uint64(2**63)
    with pytest.raises(TypeError, match="fit in int64"):
        TransitionCounts.from_array(T)


def test_ranks_by_mask_and_by_unique_agree():
    rng = np.random.default_rng(0)
    for spread in (1, 2, 1000):
        a = rng.integers(0, 50, 100) * spread - 7
        b = rng.integers(0, 50, 80) * spread - 7
        values, ra, rb = ranks(a, b)
        want = np.unique(np.concatenate([a, b]))
        assert values.tolist() == want.tolist()
        assert ra.tolist() == np.searchsorted(want, a).tolist()
        assert rb.tolist() == np.searchsorted(want, b).tolist()


def literal_counts(rows):
    """The reference: N(s, a, s') and N(s, a) by a dict, read literally off the rows."""
    triple, pair = {}, {}
    for s, a, t in rows:
        triple[s, a, t] = triple.get((s, a, t), 0) + 1
        pair[s, a] = pair.get((s, a), 0) + 1
    return triple, pair


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_model_holds_the_literal_counts_and_adjacency(seed, coded):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 30))
    rows = random_transitions(rng, n, n_actions=int(rng.integers(1, 5)),
                              n_transitions=int(rng.integers(1, 8 * n)))
    triple, pair = literal_counts(rows)
    if coded:  # as a file reader codes them: states by first appearance, decoded to strings
        codes = {}
        for s, _, t in rows:
            codes.setdefault(s, len(codes))
            codes.setdefault(t, len(codes))
        names = {c: f"s{v:03d}" for v, c in codes.items()}
        keys = sorted((codes[s], a, codes[t]) for s, a, t in triple)
        m = TransitionCounts.from_coded(
            np.array(keys, dtype=np.int64).reshape(-1, 3),
            np.array([triple[next(v for v in codes if codes[v] == s), a,
                             next(v for v in codes if codes[v] == t)] for s, a, t in keys]),
            decode_state=lambda c: [names[x] for x in c.tolist()])
        value = {f"s{v:03d}": v for v in codes}
        states = [value[x] for x in m.states]
    else:
        m = TransitionCounts.from_array(np.array(rows, dtype=np.int64))
        states = m.states
    assert states == sorted({s for s, _, _ in rows} | {t for _, _, t in rows})
    got = {(states[s], m.actions[a], states[t]): c for s, t, a, c in
           zip(m.S.tolist(), m.T.tolist(), m.A.tolist(), m.C.tolist())}
    assert got == triple
    keys = list(zip(m.S.tolist(), m.T.tolist(), m.A.tolist()))
    assert keys == sorted(keys)  # sorted by (s, s', a), distinct
    assert len(set(keys)) == len(keys)
    assert m.node_action_counts().tolist() == [pair[states[s], m.actions[a]]
                                               for s, a in zip(m.S.tolist(), m.A.tolist())]
    succ = {i: sorted({states.index(t) for s, _, t in rows if s == states[i]}) for i in range(len(states))}
    pred = {i: sorted({states.index(s) for s, _, t in rows if t == states[i]}) for i in range(len(states))}
    for (ptr, idx), want in ((m.out_csr(), succ), (m.in_csr(), pred)):
        assert [idx[ptr[i]:ptr[i + 1]].tolist() for i in range(len(states))] == [want[i] for i in range(len(states))]


def test_an_ingested_graph_keeps_its_model_until_it_changes():
    T = np.array([[0, 0, 1], [1, 0, 2], [2, 1, 0], [1, 0, 2]])
    G = ox.transition_graph(T)
    m = counts_of(G)
    assert m is not None and m.states == [0, 1, 2] and m.n_transitions == 4
    assert counts_of(G) is m  # built once
    ox.add_transitions(G, [(0, 0, 1)])  # counts changed in place
    assert counts_of(G) is None
    G = ox.transition_graph(T)
    G.remove_edge(2, 0)
    assert counts_of(G) is None
    assert counts_of(ox.transition_graph([(0, 0, 1)])) is None  # tuples: no model (read from G)


def test_a_pickled_graph_keeps_a_built_model(tmp_path):
    import pickle

    path = tmp_path / "log.csv"
    path.write_text("s,a,t\nx,0,y\ny,0,x\ny,1,z\n")
    G = ox.read_transitions(path, state="s", action="a", next_state="t")
    H = pickle.loads(pickle.dumps(G))
    assert counts_of(H).states == ["x", "y", "z"] == counts_of(G).states


@pytest.mark.parametrize("engine", ["python", "numba"])
def test_clustering_an_ingested_graph_equals_clustering_its_copy(engine):
    pytest.importorskip("numba") if engine == "numba" else None
    rng = np.random.default_rng(3)
    T = np.array(random_transitions(rng, 300, n_transitions=3000), dtype=np.int64)
    G = ox.transition_graph(T)
    assert counts_of(G) is not None and counts_of(G.copy()) is None
    for criterion, psi in (("ncut", -0.075), ("m", 50)):
        a = ox.Agglomeration(G, criterion=criterion)
        b = ox.Agglomeration(G.copy(), criterion=criterion)
        assert a.run(psi=psi, engine=engine) == b.run(psi=psi, engine=engine)
        assert a.merges == b.merges


def test_refining_an_ingested_graph_equals_refining_its_copy():
    rng = np.random.default_rng(5)
    T = np.array(random_transitions(rng, 200, n_transitions=2000), dtype=np.int64)
    G = ox.transition_graph(T)
    P = ox.agglomerative_clustering(G, psi=-0.3)
    assert counts_of(G) is not None  # the refinement reads the count model, the copy its dicts
    assert ox.refine_partition(G, P) == ox.refine_partition(G.copy(), P)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 5), st.integers(1, 6))
def test_the_growing_counts_give_the_model_of_all_batches_at_once(seed, n_actions, n_batches):
    """OGAHC's CountArrays, fed batch by batch, form the count model of the whole log."""
    from ogahc_nx._counts import CountArrays
    from ogahc_nx.sample_graph import count_transitions

    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 30))
    T = np.array(random_transitions(rng, n, n_actions=n_actions,
                                    n_transitions=int(rng.integers(1, 8 * n))), dtype=np.int64)
    grown = CountArrays()
    for batch in np.array_split(T, n_batches):
        grown.add(count_transitions([tuple(map(int, row)) for row in batch]))
        m = grown.model()
    whole = TransitionCounts.from_array(T)
    assert m.states == whole.states
    assert m.actions == whole.actions
    assert m.S.tolist() == whole.S.tolist() and m.T.tolist() == whole.T.tolist()
    assert m.A.tolist() == whole.A.tolist()
    assert m.C.tolist() == whole.C.tolist()
    assert [p.tolist() for p in m.out_csr()] == [p.tolist() for p in whole.out_csr()]
    # N(s, a) in the model's state order, as the literal sums of the log
    table = grown.node_table()
    for s, a in {(int(r[0]), int(r[1])) for r in T}:
        literal = int(((T[:, 0] == s) & (T[:, 1] == a)).sum())
        assert table[m.states.index(s), m.actions.index(a)] == literal
    for scheme in SCHEMES:
        for x, y in zip(m.weight_arrays(scheme), whole.weight_arrays(scheme)):
            assert x.tolist() == y.tolist()
