import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.envs import ClusterGridMDP, sample_trajectory
from reference import grid_rooms, literal_algorithm_2, random_transitions


def room_walk(n, seed, width=5, n_rooms=2):
    """A uniformly random walk in side-by-side rooms joined by one-cell doors."""
    transitions, rooms, doors = grid_rooms(width, width, n_rooms=n_rooms, repeats=1)
    model = {(s, a): t for s, a, t in transitions}
    cells = sorted({s for s, _ in model})
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    rng = np.random.default_rng(seed)
    s, out = cells[0], []
    for _ in range(n):
        a = moves[rng.integers(4)]
        t = model[s, a]
        out.append((s, a, t))
        s = t
    return out, rooms, doors, moves


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0, 1, 4]))
def test_online_consistency(seed, rho):
    mdp = ClusterGridMDP(10, 4, seed=seed % 1000)
    T = mdp.decode_transitions(sample_trajectory(mdp, 2000, seed=seed))
    c = ox.OGAHC(rho=rho, actions=mdp.actions)
    separated = set()
    visited = set()
    for i in range(0, len(T), 200):
        P = c.update(T[i:i + 200])
        visited |= {s for s, _, _ in T[:i + 200]} | {t for _, _, t in T[:i + 200]}
        assert sorted(v for p in P for v in p) == sorted(visited)
        label = {v: k for k, p in enumerate(P) for v in p}
        for u, v in separated:
            assert label[u] != label[v]
        nodes = sorted(label)
        separated |= {(u, v) for u in nodes for v in nodes if label[u] != label[v]}


@pytest.mark.parametrize("seed", range(5))
def test_high_connectivity_in_the_face_of_uncertainty(seed):
    _, rooms, doors, moves = room_walk(0, 0)
    model = {(s, a): t for s, a, t in grid_rooms(5, 5, n_rooms=2, repeats=1)[0]}
    cells = sorted({s for s, _ in model})
    rng = np.random.default_rng(seed)
    # Few transitions: in every state of the two rooms, two random actions tried once.
    few = [(s, moves[i], model[s, moves[i]]) for s in cells for i in rng.choice(4, 2, replace=False)]
    assert len(ox.OGAHC(rho=4, actions=moves).update(few)) == 1  # no premature bottleneck
    assert len(ox.OGAHC(rho=0, actions=moves).update(few)) > 1  # raw estimates split
    many, *_ = room_walk(20000, seed)
    (door,) = doors
    for rho in (0, 4):
        P = ox.OGAHC(rho=rho, actions=moves).update(many)
        assert len(P) == 2
        assert all(any(room <= p for p in P) for room in rooms)
        assert any(door in b for b in ox.bottlenecks(ox.transition_graph(many), P).values())


def test_observe_every():
    T, *_ = room_walk(1000, 0)
    c = ox.OGAHC(rho=1, every=250)
    results = [c.observe(*t) for t in T]
    assert [i for i, r in enumerate(results) if r is not None] == [249, 499, 749, 999]
    assert [r.n_transitions for r in c.history] == [250, 500, 750, 1000]
    batch = ox.OGAHC(rho=1)
    for i in range(0, 1000, 250):
        batch.update(T[i:i + 250])
    assert batch.partition == c.partition


def test_save_load_continue_equals_never_stopping(tmp_path):
    T, _, _, moves = room_walk(3000, 5, n_rooms=3)
    full = ox.OGAHC(rho=2, actions=moves, every=300)
    for t in T:
        full.observe(*t)
    half = ox.OGAHC(rho=2, actions=moves, every=300)
    for t in T[:1650]:  # stops with 150 pending observations
        half.observe(*t)
    path = tmp_path / "state.json"
    half.save(path)
    loaded = ox.OGAHC.load(path)
    for t in T[1650:]:
        loaded.observe(*t)
    assert [r.partition for r in loaded.history] == [r.partition for r in full.history]
    assert loaded.partition == full.partition
    assert loaded.n_transitions == full.n_transitions
    assert isinstance(next(iter(loaded.graph)), tuple)  # states come back as tuples
    assert [p.name for p in tmp_path.iterdir()] == ["state.json"]  # no temporary left


def test_bad_state_files(tmp_path):
    c = ox.OGAHC(rho=1)
    c.update(room_walk(300, 1)[0])
    path = tmp_path / "state.json"
    c.save(path)
    text = path.read_text()
    (tmp_path / "truncated.json").write_text(text[: len(text) // 2])
    with pytest.raises(ox.StateFileError, match="truncated or corrupt"):
        ox.OGAHC.load(tmp_path / "truncated.json")
    doc = json.loads(text)
    doc["payload"]["params"]["psi"] = -0.5
    (tmp_path / "edited.json").write_text(json.dumps(doc))
    with pytest.raises(ox.StateFileError, match="checksum"):
        ox.OGAHC.load(tmp_path / "edited.json")
    (tmp_path / "other.json").write_text(json.dumps({"format": "something", "payload": {}}))
    with pytest.raises(ox.StateFileError, match="not a"):
        ox.OGAHC.load(tmp_path / "other.json")
    with pytest.raises(FileNotFoundError):
        ox.OGAHC.load(tmp_path / "missing.json")


def test_save_refuses_unserialisable_states(tmp_path):
    c = ox.OGAHC(rho=0)
    c.update([(object(), 0, 1)])
    with pytest.raises(TypeError, match="cannot save state"):
        c.save(tmp_path / "s.json")
    assert not list(tmp_path.iterdir())  # nothing written


def test_offline_clustering_uses_first_m():
    T, rooms, doors, moves = room_walk(5000, 2)
    assert ox.offline_clustering(T, 100) == ox.agglomerative_clustering(ox.transition_graph(T[:100]), psi=-0.075)
    assert len(ox.offline_clustering(T, n_clusters=2)) == 2
    with pytest.raises(ValueError, match="m must be a positive int"):
        ox.offline_clustering(T, 0)


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"rho": -1}, ValueError, "rho must be a finite number >= 0"),
        ({"psi": math.nan}, ValueError, "psi must not be NaN"),
        ({"every": 0}, ValueError, "every must be a positive int"),
        ({"criterion": "ward"}, ValueError, "unknown criterion"),
        ({"weights": "counts"}, ValueError, "unknown weight scheme"),
        ({"neighbors": "cosine"}, ValueError, "neighbors must be one of"),
    ],
)
def test_bad_parameters(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        ox.OGAHC(**kwargs)


def test_neighbors_callable_returning_unknown_states():
    c = ox.OGAHC(rho=3, neighbors=lambda G, s, k: ["nowhere"])
    with pytest.raises(ValueError, match="not in G"):
        c.update([(0, 0, 1), (1, 0, 0)])


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0, 0.5, 1, 3, 7]),
       st.sampled_from(["off_policy", "on_policy", "uniform"]), st.sampled_from(["hops", "euclidean"]))
def test_fused_smoothed_weights_equal_smooth_then_weights(seed, rho, scheme, metric):
    """OGAHC's shortcut gives exactly the weights of smooth() + edge_weights()."""
    from ogahc_nx.online import _node_counts
    from ogahc_nx.smoothing import smoothed_weighted_edges

    rng = np.random.default_rng(seed)
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    T = []
    for _ in range(int(rng.integers(5, 120))):
        s = (int(rng.integers(6)), int(rng.integers(6)))
        a = moves[rng.integers(4)]
        T.append((s, a, (s[0] + a[0], s[1] + a[1]) if rng.random() < 0.8 else s))
    G = ox.transition_graph(T, actions=moves)
    expected = ox.edge_weights(ox.smooth(G, rho, neighbors=metric), scheme)
    fused = {(u, v): w for u, v, w in smoothed_weighted_edges(G, rho, _node_counts(G), scheme, neighbors=metric)}
    assert fused == expected  # exact float equality, not approximate
    previous = ox.agglomerative_clustering(G, psi=-0.3)
    c = ox.OGAHC(rho=rho, psi=-0.2, neighbors=metric, actions=moves,
                 weights=None if scheme == "off_policy" else scheme)
    c.graph, c.partition = G, previous
    assert c.update() == ox.agglomerative_clustering(
        ox.smooth(G, rho, neighbors=metric, actions=moves), psi=-0.2,
        weights=scheme, constraints=ox.PartitionConstraint(previous))


@pytest.mark.parametrize("metric", ["hops", "euclidean"])
def test_updates_equal_smooth_then_cluster_each_time(metric):
    """Every update (neighbour cache, fused weights) equals Algorithm 2 written out."""
    T, _, _, moves = room_walk(1500, 11, n_rooms=3)
    c = ox.OGAHC(rho=3, neighbors=metric, actions=moves)
    G, previous = None, []
    for i in range(0, len(T), 150):
        P = c.update(T[i:i + 150])
        G = ox.transition_graph(T[:i + 150])
        expected = ox.agglomerative_clustering(
            ox.smooth(G, 3, neighbors=metric, actions=moves), psi=-0.075,
            constraints=ox.PartitionConstraint(previous) if previous else None)
        assert P == expected
        previous = P


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 60), st.sampled_from([0, 1, 3]))
def test_ogahc_partitions_yields_each_update(seed, every, rho):
    rng = np.random.default_rng(seed)
    T = random_transitions(rng, int(rng.integers(4, 15)), n_transitions=int(rng.integers(1, 150)))
    c = ox.OGAHC(rho=rho, psi=-0.3)
    expected = [c.update(T[i:i + every]) for i in range(0, len(T), every)]
    assert list(ox.ogahc_partitions(T, every=every, rho=rho, psi=-0.3)) == expected
    # A generator of transitions is consumed chunk by chunk, with the same result.
    assert list(ox.ogahc_partitions(iter(T), every=every, rho=rho, psi=-0.3)) == expected


def test_ogahc_partitions_checks_arguments_before_reading():
    def never():
        raise AssertionError("read")
        yield
    with pytest.raises(ValueError, match="every must be a positive int"):
        ox.ogahc_partitions(never(), every=0)
    with pytest.raises(ValueError, match="rho must be"):
        ox.ogahc_partitions(never(), every=5, rho=-1)
    with pytest.raises(ValueError, match="unknown engine 'gpu'"):
        ox.ogahc_partitions(never(), every=5, engine="gpu")
    with pytest.raises(ValueError, match="history must be"):
        ox.ogahc_partitions(never(), every=5, history=-1)


@pytest.mark.parametrize("engine", ["python", "numba"])
def test_ogahc_partitions_takes_the_engine_and_history_of_ogahc(engine, monkeypatch):
    if engine == "numba":
        pytest.importorskip("numba")
    rng = np.random.default_rng(7)
    T = random_transitions(rng, 30, n_transitions=240)
    expected = []
    c = ox.OGAHC(psi=-0.3, engine="python")
    for i in range(0, len(T), 80):
        expected.append(c.update(T[i:i + 80]))
    made = []
    real = ox.OGAHC.__init__

    def spy(self, **kwargs):
        real(self, **kwargs)
        made.append(self)

    monkeypatch.setattr(ox.OGAHC, "__init__", spy)
    assert list(ox.ogahc_partitions(T, every=80, psi=-0.3, engine=engine, history=1)) == expected
    (clusterer,) = made
    assert clusterer.engine == engine and len(clusterer.history) == 1


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0, 1, 3]), st.integers(5, 25),
       st.sampled_from([-0.6, -0.3, -0.075]))
def test_ogahc_equals_the_literal_algorithm_2(seed, rho, every, psi):
    rng = np.random.default_rng(seed)
    T = random_transitions(rng, int(rng.integers(4, 10)), n_actions=2,
                           n_transitions=int(rng.integers(5, 60)))
    chunks = [T[i:i + every] for i in range(0, len(T), every)]
    c = ox.OGAHC(rho=rho, psi=psi, neighbors="hops", actions=[0, 1])
    assert [c.update(chunk) for chunk in chunks] == literal_algorithm_2(
        chunks, psi=psi, rho=rho, metric="hops", actions=[0, 1])
