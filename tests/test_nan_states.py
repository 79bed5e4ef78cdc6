"""NaN is refused as a state or action by every entry point of the API, naming the transition.

NaN is unequal to itself: accepted, every NaN would become a state of its own (two ``nan``
nodes, ``frozenset({nan, nan, 1})``). The file readers refuse it as a missing value; these
tests cover the functions that take transitions directly.
"""
import math
from decimal import Decimal
from types import SimpleNamespace

import networkx as nx
import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.sample_graph import _holds_nan

NAN = math.nan
BAD = [
    ([(NAN, 0, 1), (1, 0, NAN)], "transition 0: s nan is NaN"),
    ([(0, 0, 1), (1, 0, (2, NAN))], "transition 1: s_next (2, nan) holds NaN"),
    ([(0, 0, 1), (1, 0, 2), ((0, (1, np.float64("nan"))), 0, 1)],
     "transition 2: s (0, (1, np.float64(nan))) holds NaN"),
    ([(0, NAN, 1)], "transition 0: a nan is NaN"),
    ([(0, 0, 0.5, float("nan"))], "transition 0: s_next nan is NaN"),  # (s, a, r, s')
]


@pytest.mark.parametrize("transitions, message", BAD)
def test_transition_graph_refuses_nan(transitions, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        ox.transition_graph(transitions)


@pytest.mark.parametrize("transitions, message", BAD[:2])
def test_add_transitions_refuses_nan_and_leaves_the_graph(transitions, message):
    G = ox.transition_graph([(0, 0, 1)])
    before = nx.to_dict_of_dicts(G), dict(G.nodes(data=True))
    with pytest.raises(ValueError, match="NaN"):
        ox.add_transitions(G, transitions)
    assert (nx.to_dict_of_dicts(G), dict(G.nodes(data=True))) == before


def test_an_object_array_with_nan_is_refused():
    with pytest.raises(ValueError, match="transition 1: s_next nan is NaN"):
        ox.transition_graph(np.array([[0, 0, 1], [1, 0, NAN]], dtype=object))


def test_ogahc_update_refuses_nan_and_is_unchanged():
    clusterer = ox.OGAHC(psi=-0.6, rho=0)
    first = clusterer.update([(0, 0, 1), (1, 0, 0)])
    with pytest.raises(ValueError, match="transition 1: s_next nan is NaN"):
        clusterer.update([(0, 0, 1), (1, 0, NAN)])
    assert clusterer.partition == first and clusterer.n_transitions == 2
    assert all(not _holds_nan(v) for v in clusterer.graph)


def test_ogahc_observe_refuses_nan_before_it_is_pending():
    clusterer = ox.OGAHC(psi=-0.6, rho=0)
    clusterer.observe(0, 0, 1)
    with pytest.raises(ValueError, match="transition 1: s_next nan is NaN"):
        clusterer.observe(1, 0, NAN)
    assert clusterer.update() == [frozenset({0, 1})]  # the good observation is kept


def test_ogahc_partitions_and_offline_clustering_refuse_nan():
    with pytest.raises(ValueError, match="NaN"):
        list(ox.ogahc_partitions([(NAN, 0, 1), (1, 0, NAN)], every=1))
    with pytest.raises(ValueError, match="NaN"):
        ox.offline_clustering([(NAN, 0, 1), (1, 0, NAN)])


def test_agglomeration_from_transitions_refuses_a_nan_array():
    with pytest.raises(TypeError, match="integer"):
        ox.Agglomeration.from_transitions(np.array([[0, 0, 1], [1, 0, NAN]]))


def test_from_episodes_refuses_nan_observations():
    ep = SimpleNamespace(observations=np.array([[0.0, 1.0], [0.0, NAN], [1.0, 1.0]]),
                         actions=[0, 1])
    with pytest.raises(ValueError, match=r"transition 0: s_next \(0.0, nan\) holds NaN"):
        ox.from_episodes([ep])


def test_recorder_refuses_nan_observations():
    gym = pytest.importorskip("gymnasium")

    class NanEnv(gym.Env):
        observation_space = gym.spaces.Box(-1.0, 1.0, shape=(1,))
        action_space = gym.spaces.Discrete(2)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            return np.zeros(1, dtype=np.float32), {}

        def step(self, action):
            return np.full(1, np.nan, dtype=np.float32), 0.0, False, False, {}

    for kwargs in ({"graph": nx.DiGraph()}, {"clusterer": ox.OGAHC()}):
        rec = ox.TransitionRecorder(NanEnv(), **kwargs)
        rec.reset(seed=0)
        with pytest.raises(ValueError, match="s_next .*NaN"):
            rec.step(0)


@pytest.mark.parametrize("value, expected", [
    (NAN, True), (np.float32("nan"), True), ((1, (2, (3, NAN))), True),
    (frozenset({1, NAN}), True), (complex(0, NAN), True), (Decimal("NaN"), True),
    (1, False), ("nan", False), ((1, 2.5, "x"), False), (None, False), (math.inf, False),
])
def test_holds_nan(value, expected):
    assert _holds_nan(value) is expected
