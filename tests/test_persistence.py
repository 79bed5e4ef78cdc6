import json

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.persistence import (
    StateFileError,
    decode_value,
    encode_value,
    graph_from_json,
    graph_to_json,
    read_checked_json,
    write_json_atomic,
)
from reference import random_transitions

KIND = "ogahc_nx.test/1"

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=5))
values = st.recursive(scalars, lambda inner: st.tuples(inner, inner) | st.frozensets(scalars, max_size=3),
                      max_leaves=6)


@settings(max_examples=100, deadline=None)
@given(values)
def test_values_round_trip_through_json(x):
    back = decode_value(json.loads(json.dumps(encode_value(x))))
    assert back == x and type(back) is type(x)


def test_numpy_values_are_saved_as_plain_numbers_and_tuples():
    assert encode_value(np.int64(3)) == 3 and type(encode_value(np.int64(3))) is int
    assert decode_value(encode_value(np.array([1, 2]))) == (1, 2)


def test_unsaveable_and_unknown_values():
    with pytest.raises(TypeError, match="cannot save state"):
        encode_value(object(), what="state")
    with pytest.raises(StateFileError, match="unknown tagged value"):
        decode_value({"set": [1]})
    with pytest.raises(StateFileError, match="untagged list"):
        decode_value([1, 2])


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_graph_round_trip(seed):
    G = ox.transition_graph(random_transitions(np.random.default_rng(seed), 12))
    H = graph_from_json(json.loads(json.dumps(graph_to_json(G))))
    assert nx.utils.graphs_equal(G, H) and H.graph["actions"] == G.graph["actions"]


def test_checked_file_round_trip(tmp_path):
    path = tmp_path / "state.json"
    payload = {"a": [1, 2.5, None], "b": "x"}
    write_json_atomic(path, payload, kind=KIND)
    assert read_checked_json(path, kind=KIND) == payload
    assert [p.name for p in tmp_path.iterdir()] == ["state.json"]  # no temporary left


def test_checksum_catches_an_edit(tmp_path):
    path = tmp_path / "state.json"
    write_json_atomic(path, {"n": 1}, kind=KIND)
    doc = json.loads(path.read_text())
    doc["payload"]["n"] = 2
    path.write_text(json.dumps(doc))
    with pytest.raises(StateFileError, match="checksum mismatch"):
        read_checked_json(path, kind=KIND)


@pytest.mark.parametrize("text, match", [
    ('{"format": "ogahc_nx.test/1", "sha', "truncated or corrupt JSON"),
    ('{"format": "other/1", "sha256": "", "payload": {}}', "not a ogahc_nx.test/1 state file"),
    ("[1, 2]", "not a ogahc_nx.test/1 state file"),
    ('{"format": "ogahc_nx.test/1", "sha256": "00"}', "checksum mismatch"),
])
def test_bad_files(tmp_path, text, match):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(StateFileError, match=match):
        read_checked_json(path, kind=KIND)


def test_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_checked_json(tmp_path / "nowhere.json", kind=KIND)


def test_a_failed_write_keeps_the_old_file(tmp_path):
    path = tmp_path / "state.json"
    write_json_atomic(path, {"n": 1}, kind=KIND)
    with pytest.raises(ValueError):
        write_json_atomic(path, {"n": float("nan")}, kind=KIND)  # JSON has no NaN
    assert read_checked_json(path, kind=KIND) == {"n": 1}


def test_ogahc_state_with_a_callable_needs_it_again(tmp_path):
    c = ox.OGAHC(rho=2, neighbors=lambda G, s, k: [t for t in G if t != s][:k])
    c.update([(0, 0, 1), (1, 0, 2)])
    c.save(tmp_path / "c.json")
    with pytest.raises(StateFileError, match="callable neighbors"):
        ox.OGAHC.load(tmp_path / "c.json")
    loaded = ox.OGAHC.load(tmp_path / "c.json", neighbors=lambda G, s, k: [t for t in G if t != s][:k])
    assert loaded.partition == c.partition
