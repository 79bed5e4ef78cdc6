"""OGAHC never loses or half-applies data, and keeps a compact, bounded, exact history."""
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.online import _FORMAT
from ogahc_nx.persistence import read_checked_json, write_json_atomic
from reference import literal_algorithm_2, random_transitions

POISON = 999  # a state whose presence makes the neighbours callable fail


def near(G, s, k):
    """Nearest other integer states; fails once the poison state is in the graph."""
    if POISON in G:
        raise RuntimeError("poisoned neighbours")
    return sorted((t for t in G if t != s), key=lambda t: (abs(t - s), t))[:k]


def snapshot(c, tmp_path, name):
    """Everything that defines the model: the saved bytes (timings zeroed) and the live state."""
    path = tmp_path / f"{name}.json"
    c.save(path)
    payload = json.loads(path.read_text())["payload"]
    for record in payload["history"]["records"]:
        record[1] = 0.0
    graph = ([(v, list(d["action_counts"].items())) for v, d in c.graph.nodes(data=True)],
             [(u, v, list(d["action_counts"].items())) for u, v, d in c.graph.edges(data=True)],
             list(c.graph.graph["actions"]))
    return (json.dumps(payload), graph, c.partition, [r.partition for r in c.history],
            [r.n_transitions for r in c.history], c.n_transitions, c.n_updates, list(c._pending))


def test_a_bad_observation_keeps_the_pending_ones():
    c = ox.OGAHC(rho=0, every=5)
    c.observe(0, 0, 1)
    c.observe(1, 0, 0)
    with pytest.raises(TypeError, match="observe: s_next must be hashable, got \\[2\\]"):
        c.observe(1, 0, [2])
    assert c._pending == [(0, 0, 1), (1, 0, 0)]
    assert c.graph.number_of_nodes() == 0 and c.n_transitions == 0
    assert c.update() == ox.OGAHC(rho=0).update([(0, 0, 1), (1, 0, 0)])
    assert c.n_transitions == 2


@pytest.mark.parametrize("bad, exc", [
    ([(0, 0, 1), (1, [0], 0)], TypeError),  # unhashable action
    ([(0, 0, 1), (1, 0)], ValueError),  # wrong length
    ([(0, 0, 1), 5], TypeError),  # not a tuple
    (np.array([[0, 0, 1], [1, 0, np.nan]]), TypeError),  # NaN: not an integer array
    (np.array([0, 0, 1]), ValueError),  # wrong shape
])
def test_a_failed_update_changes_nothing(tmp_path, bad, exc):
    c = ox.OGAHC(rho=1, neighbors=near)
    c.update([(0, 0, 1), (1, 1, 2)])
    c.observe(2, 0, 3)
    before = snapshot(c, tmp_path, "before")
    with pytest.raises(exc):
        c.update(bad)
    assert snapshot(c, tmp_path, "after") == before


def test_an_interrupt_inside_the_clustering_is_rolled_back(tmp_path):
    def interrupted(G, s, k):
        if POISON in G:
            raise KeyboardInterrupt
        return near(G, s, k)
    c = ox.OGAHC(rho=1, neighbors=interrupted)
    c.update([(0, 0, 1), (1, 1, 2)])
    before = snapshot(c, tmp_path, "before")
    with pytest.raises(KeyboardInterrupt):
        c.update([(2, 0, POISON), (0, 0, 1)])
    assert snapshot(c, tmp_path, "after") == before


def test_a_failure_inside_the_clustering_is_rolled_back(tmp_path):
    c = ox.OGAHC(rho=1, neighbors=near, every=3)
    c.update([(0, 0, 1), (1, 1, 2), (2, 0, 0)])
    c.observe(2, 1, 1)
    before = snapshot(c, tmp_path, "before")
    # New states, new edges, new counts on old states and a new action: all taken out.
    with pytest.raises(RuntimeError, match="poisoned"):
        c.update([(0, 0, 1), (0, 5, 7), (7, 0, POISON), (1, 0, 2)])
    assert snapshot(c, tmp_path, "after") == before
    c.observe(1, 0, 0)
    with pytest.raises(RuntimeError, match="poisoned"):  # the third observation triggers
        c.observe(0, 1, POISON)
    assert c._pending == [(2, 1, 1), (1, 0, 0)]


def test_a_new_action_seen_only_at_a_new_state_is_rolled_back(tmp_path):
    # The action set is copied before it changes; a new action whose source state is new
    # too was once missed, so the failed update left it in the graph's actions.
    c = ox.OGAHC(rho=1, neighbors=near)
    c.update([(0, 0, 0), (0, 0, 1)])
    before = snapshot(c, tmp_path, "before")
    with pytest.raises(RuntimeError, match="poisoned"):
        c.update([(5, 9, POISON)])
    assert snapshot(c, tmp_path, "after") == before
    assert c.graph.graph["actions"] == {0}


good_transition = st.tuples(st.integers(0, 7), st.integers(0, 2), st.integers(0, 7))
bad_transition = st.sampled_from([(0, [1], 2), ({0: 1}, 0, 1), (0, 1), (0, 1, 2, 3, 4), 7, None])


@st.composite
def operations(draw):
    ops = []
    for _ in range(draw(st.integers(1, 14))):
        kind = draw(st.sampled_from(["obs", "obs", "obs_bad", "upd", "upd_array", "upd_bad",
                                     "upd_nan", "upd_poison"]))
        if kind == "obs":
            ops.append((kind, draw(good_transition)))
        elif kind == "obs_bad":
            ops.append((kind, draw(st.sampled_from([(0, [1], 2), ({1}, 0, 1), (0, 0, {})]))))
        else:
            batch = draw(st.lists(good_transition, max_size=8))
            if kind == "upd_bad":
                batch.insert(draw(st.integers(0, len(batch))), draw(bad_transition))
            elif kind == "upd_poison":
                batch.append((draw(st.integers(0, 7)), 0, POISON))
            ops.append((kind, batch))
    return ops


@settings(max_examples=60, deadline=None)
@given(operations(), st.sampled_from([None, 2, 3]), st.sampled_from([None, 0, 2]))
def test_good_and_bad_interleaved_equal_only_the_good(tmp_path_factory, ops, every, history):
    """Hypothesis: afterwards the model equals one that saw only the good calls."""
    tmp_path = tmp_path_factory.mktemp("states")
    mixed = ox.OGAHC(rho=1, psi=-0.3, neighbors=near, every=every, history=history)
    clean = ox.OGAHC(rho=1, psi=-0.3, neighbors=near, every=every, history=history)
    for kind, x in ops:
        if kind == "obs":
            assert mixed.observe(*x) == clean.observe(*x)
        elif kind == "obs_bad":
            with pytest.raises(TypeError):
                mixed.observe(*x)
        elif kind in ("upd", "upd_array"):
            batch = np.array(x, dtype=np.int64).reshape(-1, 3) if kind == "upd_array" else x
            assert mixed.update(batch) == clean.update(batch)
        elif kind == "upd_nan":
            with pytest.raises(TypeError):
                mixed.update(np.array(x + [(0, 0, np.nan)], dtype=float))
        else:
            with pytest.raises((TypeError, ValueError, RuntimeError)):
                mixed.update(x)
    assert snapshot(mixed, tmp_path, "mixed") == snapshot(clean, tmp_path, "clean")


# -- the history ---------------------------------------------------------------------------
def chunks_of(seed, n_states=30, every=40):
    T = random_transitions(np.random.default_rng(seed), n_states, n_transitions=600)
    return [T[i:i + every] for i in range(0, len(T), every)]


@pytest.mark.parametrize("seed", range(3))
def test_history_records_give_each_updates_partition(seed):
    chunks = chunks_of(seed)
    c = ox.OGAHC(rho=1, psi=-0.2)
    returned = [c.update(chunk) for chunk in chunks]
    assert [r.partition for r in c.history] == returned
    assert [r.n_clusters for r in c.history] == [len(P) for P in returned]
    assert [r.n_states for r in c.history] == [sum(map(len, P)) for P in returned]
    assert all(r.labels.dtype == np.uint8 for r in c.history)  # fewer than 256 clusters
    for a, b in zip(c.history, c.history[1:]):  # an unchanged partition shares its labels
        assert (a.labels is b.labels) == (a.partition == b.partition)


def test_history_limit():
    chunks = chunks_of(0)
    full = ox.OGAHC(rho=1, psi=-0.2)
    last3 = ox.OGAHC(rho=1, psi=-0.2, history=3)
    off = ox.OGAHC(rho=1, psi=-0.2, history=0)
    for chunk in chunks:
        assert full.update(chunk) == last3.update(chunk) == off.update(chunk)
    def fields(records):
        return [(r.n_transitions, r.partition) for r in records]
    assert fields(last3.history) == fields(full.history[-3:]) and off.history == []
    assert full.n_updates == last3.n_updates == off.n_updates == len(chunks) == len(full.history)
    assert f"{len(chunks)} updates" in repr(off)
    for bad in (-1, 1.5, True, "all"):
        with pytest.raises(ValueError, match="history must be None"):
            ox.OGAHC(history=bad)


def test_update_record_from_a_partition_and_read_only():
    r = ox.UpdateRecord(3, [frozenset({0, 1}), frozenset({2})], 0.5)
    assert (r.n_transitions, r.n_clusters, r.n_states, r.seconds) == (3, 2, 3, 0.5)
    assert r.partition == [frozenset({0, 1}), frozenset({2})] and r.labels is None
    with pytest.raises(AttributeError, match="read-only"):
        r.seconds = 1.0
    c = ox.OGAHC(rho=0, psi=-0.5)
    c.update([(0, 0, 1), (1, 0, 0)])
    assert c.history[0] == ox.UpdateRecord(2, [frozenset({0, 1})], c.history[0].seconds)


def test_a_clusterer_pickles_and_copies_with_its_history():
    import copy
    import pickle

    c = ox.OGAHC(rho=1, psi=-0.2)
    for chunk in chunks_of(4)[:5]:
        c.update(chunk)
    twins = [pickle.loads(pickle.dumps(c)), copy.deepcopy(c)]
    for twin in twins:
        assert twin.history == c.history and twin.partition == c.partition
        assert twin.history[0]._states is twin.history[-1]._states is twin._index.states
    expected = c.update(chunks_of(4)[5])
    for twin in twins:  # they continue as the original does
        assert twin.update(chunks_of(4)[5]) == expected
        assert [r.partition for r in twin.history] == [r.partition for r in c.history]


@pytest.mark.parametrize("history", [None, 0, 4])
def test_save_load_continue_is_exact(tmp_path, history):
    chunks = chunks_of(1, n_states=12)  # 12 states: the literal Algorithm 2 takes 1 s, not 15
    full = ox.OGAHC(rho=2, psi=-0.2, history=history)
    half = ox.OGAHC(rho=2, psi=-0.2, history=history)
    for chunk in chunks:
        full.update(chunk)
    for chunk in chunks[:7]:
        half.update(chunk)
    half.save(tmp_path / "half.json")
    loaded = ox.OGAHC.load(tmp_path / "half.json")
    assert loaded.history == half.history and loaded.history_limit == history
    for chunk in chunks[7:]:
        loaded.update(chunk)
    assert snapshot(loaded, tmp_path, "a")[:-1] == snapshot(full, tmp_path, "b")[:-1]
    if history is None:
        assert [r.partition for r in loaded.history] == literal_algorithm_2(
            chunks, psi=-0.2, rho=2, metric="hops")


def test_the_first_state_file_format_still_loads(tmp_path):
    c = ox.OGAHC(rho=1, psi=-0.2)
    for chunk in chunks_of(2)[:4]:
        c.update(chunk)
    c.save(tmp_path / "new.json")
    payload = read_checked_json(tmp_path / "new.json", kind=_FORMAT)
    payload["history"] = [[r.n_transitions, [sorted(p) for p in r.partition], r.seconds]
                          for r in c.history]
    del payload["n_updates"], payload["params"]["history"]
    write_json_atomic(tmp_path / "old.json", payload, kind=_FORMAT)
    old = ox.OGAHC.load(tmp_path / "old.json")
    assert old.history == c.history and old.n_updates == 4


def edited(tmp_path, edit):
    """A state file whose payload ``edit`` changed, with a valid checksum."""
    c = ox.OGAHC(rho=1, psi=-0.2)
    for chunk in chunks_of(3)[:5]:
        c.update(chunk)
    c.save(tmp_path / "good.json")
    payload = read_checked_json(tmp_path / "good.json", kind=_FORMAT)
    edit(payload)
    path = tmp_path / "edited.json"
    write_json_atomic(path, payload, kind=_FORMAT)
    return path


def set_labels(k, labels):
    def edit(payload):
        payload["history"]["records"][k][2] = int(max(labels)) + 1
        payload["history"]["records"][k][3] = {"dtype": "|u1", "data": __import__("base64").b64encode(
            np.array(labels, dtype=np.uint8).tobytes()).decode()}
    return edit


@pytest.mark.parametrize("edit, match", [
    (lambda p: p["history"]["records"][1].__setitem__(2, 99), "clusters, but its labels"),
    (lambda p: p["history"]["records"][0].__setitem__(3, {"dtype": "<f8", "data": "AA=="}),
     "not a base64 array of unsigned integers"),
    (lambda p: p["history"]["records"][0].__setitem__(3, [[p["history"]["states"][1]]]),
     "does not cover exactly the states known"),
    (lambda p: p["history"]["records"][0].__setitem__(3, [p["history"]["states"][:2]] * 2),
     "does not cover exactly the states known"),
    (lambda p: p["history"]["records"][0].__setitem__(3, None), "there is none"),
    (lambda p: p["history"]["records"][2].__setitem__(0, 1), "fewer states or transitions"),
    (lambda p: p["history"]["records"][-1].__setitem__(0, 10**6), "the last history record has"),
    (lambda p: p["history"]["records"][0].__setitem__(1, -1.0), "not a non-negative number"),
    (lambda p: p["history"]["states"].append(12345), "not in the graph"),
    (lambda p: p["history"]["states"].__setitem__(1, p["history"]["states"][0]), "lists a state twice"),
    (lambda p: p.__setitem__("n_updates", 2), "made only 2 updates"),
    (lambda p: p["params"].__setitem__("history", 2), "more than its limit"),
    (lambda p: p.__setitem__("n_transitions", -3), "not a non-negative integer"),
    (lambda p: p["pending"].append([[1], 0, 1]), "untagged list"),
    (lambda p: p["graph"]["nodes"][0][1].append([0, -1]), "not a non-negative integer"),
])
def test_inconsistent_state_files_are_refused_naming_the_file(tmp_path, edit, match):
    path = edited(tmp_path, edit)
    with pytest.raises(ox.StateFileError, match=match) as info:
        ox.OGAHC.load(path)
    assert str(info.value).startswith(f"{path}: ")


def test_a_history_that_breaks_the_constraints_is_refused(tmp_path):
    def edit(payload):
        # The first record puts every state in a cluster of its own: every later
        # partition then merges states that it separated.
        first = ox.OGAHC.load(tmp_path / "good.json").history[0]
        assert first.n_clusters < first.n_states
        records = payload["history"]["records"]
        original = records[0][3]
        set_labels(0, list(range(first.n_states)))(payload)
        if records[1][3] is None:
            records[1][3] = original  # the second record keeps its partition
    path = edited(tmp_path, edit)
    with pytest.raises(ox.StateFileError, match="merges states that the update before it separated"):
        ox.OGAHC.load(path)
