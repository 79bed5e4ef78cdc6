"""ox.from_arrays: rows of observations, actions and next observations, with flags."""
from collections import Counter

import numpy as np
import pytest

import ogahc_nx as ox


def counts_of(G):
    return Counter({(s, a, t): c for s, t, ac in G.edges(data="action_counts")
                    for a, c in ac.items()})


def test_rows_are_counted_like_transition_graph():
    rng = np.random.default_rng(0)
    obs = rng.integers(0, 3, (200, 2))
    nxt = rng.integers(0, 3, (200, 2))
    acts = rng.integers(0, 4, (200, 1))
    G = ox.from_arrays(obs, acts, nxt, action_set=range(5))
    reference = Counter((tuple(s), int(a[0]), tuple(t)) for s, a, t in zip(obs.tolist(), acts, nxt.tolist()))
    assert counts_of(G) == reference
    assert G.graph["actions"] == set(range(5))
    assert "terminal_states" not in G.graph


def test_terminal_states_are_terminated_and_not_truncated():
    obs, nxt = np.arange(6), np.arange(1, 7)
    G = ox.from_arrays(obs, np.zeros(6, dtype=int), nxt,
                       terminated=[0, 1, 0, 1, 1, 0], truncated=[False, False, False, True, False, True])
    assert G.graph["terminal_states"] == {2, 5}
    G = ox.from_arrays(obs, np.zeros(6, dtype=int), nxt, terminated=np.array([0, 1, 0, 1, 1, 0]))
    assert G.graph["terminal_states"] == {2, 4, 5}


def test_flags_must_be_boolean():
    with pytest.raises(ox.ParameterError, match=r"terminated must be booleans \(or 0 and 1\), got 2 in row 1"):
        ox.from_arrays([0, 1], [0, 0], [1, 2], terminated=[0, 2])
    with pytest.raises(ox.ParameterError, match="terminated must be booleans"):
        ox.from_arrays([0, 1], [0, 0], [1, 2], terminated=["yes", "no"])
    with pytest.raises(ox.ParameterError, match=r"truncated must hold one flag per transition \(2\)"):
        ox.from_arrays([0, 1], [0, 0], [1, 2], terminated=[0, 1], truncated=[0, 1, 0])
    with pytest.raises(ox.ParameterError, match="truncated needs terminated"):
        ox.from_arrays([0, 1], [0, 0], [1, 2], truncated=[0, 1])


def test_one_hot_rows_become_their_index():
    eye = np.eye(5, dtype=np.float32)
    G = ox.from_arrays(eye[[0, 1, 2]], [1, 1, 1], eye[[1, 2, 3]], one_hot=True)
    assert sorted(G.edges()) == [(0, 1), (1, 2), (2, 3)]
    bad = eye[[1, 2, 3]].copy()
    bad[2] = [0, 0, 0, 0, 0]
    with pytest.raises(ox.ParameterError, match=r"next_observations row 2 is not one-hot: \[0\.0, 0\.0"):
        ox.from_arrays(eye[[0, 1, 2]], [1, 1, 1], bad, one_hot=True)
    bad[2] = [0, 0, 2, 0, 0]
    with pytest.raises(ox.ParameterError, match="row 2 is not one-hot"):
        ox.from_arrays(eye[[0, 1, 2]], [1, 1, 1], bad, one_hot=True)


def test_dict_observations_and_state_fn():
    obs = {"img": np.zeros((3, 2, 2)), "pos": np.array([[0, 0], [0, 1], [1, 1]])}
    nxt = {"img": np.zeros((3, 2, 2)), "pos": np.array([[0, 1], [1, 1], [1, 0]])}
    G = ox.from_arrays(obs, [0, 1, 2], nxt, state_fn=lambda o: tuple(o["pos"].tolist()))
    assert sorted(G.edges()) == [((0, 0), (0, 1)), ((0, 1), (1, 1)), ((1, 1), (1, 0))]
    G = ox.from_arrays(obs, [0, 1, 2], nxt, state_key="pos", dims=[1])
    assert sorted(G) == [0, 1]
    with pytest.raises(ox.ParameterError, match=r"observations are dictionaries \(keys \['img', 'pos'\]\)"):
        ox.from_arrays(obs, [0, 1, 2], nxt)
    with pytest.raises(ox.ParameterError, match="dims must index the 2 components"):
        ox.from_arrays(obs, [0, 1, 2], nxt, state_key="pos", dims=[2])


def test_images_give_nested_tuples_and_a_state_fn_can_reduce_them():
    imgs = np.zeros((4, 3, 2, 2), dtype=np.uint8)
    imgs[np.arange(4), 0, 0, 0] = [0, 1, 2, 3]
    G = ox.from_arrays(imgs[:3], [0, 0, 0], imgs[1:])
    assert G.number_of_nodes() == 4 and isinstance(next(iter(G)), tuple)
    G = ox.from_arrays(imgs[:3], [0, 0, 0], imgs[1:], state_fn=lambda im: int(im[0, 0, 0]))
    assert sorted(G.edges()) == [(0, 1), (1, 2), (2, 3)]


def test_abstraction_maps_the_terminal_states_too():
    obs = np.array([[0.1], [0.6], [1.1]])
    nxt = np.array([[0.6], [1.1], [1.6]])
    G = ox.from_arrays(obs, [0, 0, 0], nxt, terminated=[0, 0, 1],
                       abstraction=ox.GridAbstraction(0.5))
    assert sorted(G.edges()) == [((0,), (1,)), ((1,), (2,)), ((2,), (3,))]
    assert G.graph["terminal_states"] == {(3,)}


def test_rows_must_match():
    with pytest.raises(ox.ParameterError, match="actions has 2 rows, observations 3"):
        ox.from_arrays([0, 1, 2], [0, 0], [1, 2, 3])


def test_rows_of_dicts_need_a_state_fn():
    rows = [{"pos": 0}, {"pos": 1}]
    with pytest.raises(ox.ParameterError, match="observations row 0 is a dict, not a hashable state"):
        ox.from_arrays(rows, [0, 0], rows[::-1])
    G = ox.from_arrays(rows, [0, 0], rows[::-1], state_fn=lambda o: o["pos"])
    assert sorted(G.edges()) == [(0, 1), (1, 0)]


def test_integer_rows_take_the_array_path_with_the_same_graph():
    rng = np.random.default_rng(5)
    s, a, t = rng.integers(0, 20, 500), rng.integers(0, 3, 500), rng.integers(0, 20, 500)
    G = ox.from_arrays(s[:, None], a[:, None], t, action_set=[0, 1, 2, 3])
    H = ox.transition_graph(list(zip(s.tolist(), a.tolist(), t.tolist())), actions=[0, 1, 2, 3])
    assert dict(G.nodes(data=True)) == dict(H.nodes(data=True))
    assert sorted(G.edges(data=True)) == sorted(H.edges(data=True))
    assert G.graph["actions"] == H.graph["actions"]
    assert all(type(v) is int for v in G) and all(type(x) is int for _, _, c in G.edges(data="action_counts") for x in c)
