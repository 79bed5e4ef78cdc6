"""Tests of ogahc_nx.io: episode rows of a file and Minari-shaped episode records."""
from collections import Counter
from types import SimpleNamespace

import numpy as np
import pytest

from ogahc_nx.io import (
    TransitionFileError,
    episode_transitions,
    from_episodes,
    iter_transition_chunks,
    read_transitions,
)
from ogahc_nx.sample_graph import transition_graph

from io_files import (
    triple_counts,
    write_csv,
    write_parquet,
    WRITERS,
    random_episodes,
)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet", "npz"])
def test_episode_rows_do_not_depend_on_chunk_size(tmp_path, fmt):
    rows, transitions = random_episodes(seed=4)
    path = WRITERS[fmt](tmp_path / f"ep.{fmt}", ["episode", "state", "action"], rows)
    expected = Counter(transitions)
    for chunk_size in (1, 2, 3, 5, len(rows) - 1, len(rows), 1 << 20):
        G = read_transitions(path, episode="episode", chunk_size=chunk_size)
        assert triple_counts(G) == expected, chunk_size
        streamed = Counter()
        for chunk in iter_transition_chunks(path, episode="episode", chunk_size=chunk_size):
            assert len(chunk) <= chunk_size + 1
            streamed.update(map(tuple, chunk.tolist()))
        assert streamed == expected, chunk_size


def test_episode_rows_order_and_boundaries(tmp_path):
    # A one-step episode makes no transition; the same state in the next episode does
    # not join it.
    rows = [(1, "a", 0), (1, "b", 1), (2, "b", 0), (3, "c", 1), (3, "a", 1), (3, "b", 0)]
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], rows)
    G = read_transitions(path, episode="episode", chunk_size=2)
    assert triple_counts(G) == {("a", 0, "b"): 1, ("c", 1, "a"): 1, ("a", 1, "b"): 1}
    # Chunks of rows [1a 1b | 2b 3c | 3a 3b]: the middle one makes no transition (and is
    # skipped), the last one starts with the row carried over from the middle one.
    assert list(iter_transition_chunks(path, episode="episode", chunk_size=2)) == [
        [("a", 0, "b")], [("c", 1, "a"), ("a", 1, "b")]
    ]


@pytest.mark.parametrize("fmt", ["csv", "jsonl", "parquet"])
def test_episode_last_action_may_be_missing(tmp_path, fmt):
    rows = [(0, 5, 1), (0, 6, 1), (0, 7, None), (1, 5, 0), (1, 4, None)]
    path = WRITERS[fmt](tmp_path / f"ep.{fmt}", ["episode", "state", "action"], rows)
    for chunk_size in (1, 2, 3, 100):
        G = read_transitions(path, episode="episode", chunk_size=chunk_size)
        assert triple_counts(G) == {(5, 1, 6): 1, (6, 1, 7): 1, (5, 0, 4): 1}


@pytest.mark.parametrize("chunk_size", [1, 2, 100])
def test_episode_missing_action_inside_episode(tmp_path, chunk_size):
    rows = [(0, 5, 1), (0, 6, None), (0, 7, 1), (0, 8, None)]
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], rows)
    with pytest.raises(TransitionFileError, match=r"ep\.csv, line 3, column 'action'"):
        read_transitions(path, episode="episode", chunk_size=chunk_size)


@pytest.mark.parametrize("chunk_size", [1, 2, 100])
def test_episode_rows_must_be_contiguous(tmp_path, chunk_size):
    rows = [(0, 5, 1), (0, 6, 1), (1, 5, 0), (0, 7, 0)]
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], rows)
    with pytest.raises(
        TransitionFileError, match=r"line 5, column 'episode': episode 0 appears again"
    ):
        read_transitions(path, episode="episode", chunk_size=chunk_size)


def test_episode_with_next_state_is_refused(tmp_path):
    path = write_csv(tmp_path / "ep.csv", ["episode", "state", "action"], [(0, 1, 1)])
    with pytest.raises(ValueError, match="next_state cannot be given with episode"):
        read_transitions(path, episode="episode", next_state="state")


def test_episode_multi_column_states(tmp_path):
    rows = [(0, 0, 0, "E"), (0, 1, 0, "S"), (0, 1, 1, None), (1, 0, 0, "S"), (1, 0, 1, "E")]
    path = write_parquet(tmp_path / "ep.parquet", ["episode", "x", "y", "action"], rows)
    G = read_transitions(path, state=["x", "y"], episode="episode", chunk_size=2)
    assert triple_counts(G) == {
        ((0, 0), "E", (1, 0)): 1, ((1, 0), "S", (1, 1)): 1, ((0, 0), "S", (0, 1)): 1
    }


def test_from_episodes_objects_and_dicts():
    ep1 = SimpleNamespace(
        id=0,
        observations=np.array([0, 4, 8, 9], dtype=np.int64),
        actions=np.array([1, 1, 2]),
        rewards=np.zeros(3),
        terminations=np.array([False, False, True]),
        truncations=np.array([False, False, False]),
    )
    ep2 = {"observations": [0, 1], "actions": [np.int64(2)]}
    transitions = list(episode_transitions([ep1, ep2]))
    assert transitions == [(0, 1, 4), (4, 1, 8), (8, 2, 9), (0, 2, 1)]
    assert all(type(x) is int for t in transitions for x in t)
    G = from_episodes([ep1, ep2], actions=range(4))
    assert triple_counts(G) == Counter(transitions)
    assert G.graph["actions"] == {0, 1, 2, 3}


def test_from_episodes_array_and_dict_observations():
    ep = {"observations": np.array([[0.0, 1.0], [0.5, 1.0]]), "actions": np.array([[1, 0]])}
    assert list(episode_transitions([ep])) == [((0.0, 1.0), (1, 0), (0.5, 1.0))]
    dict_ep = {
        "observations": {"pos": np.array([0, 1, 2]), "key": np.array([0, 0, 1])},
        "actions": np.array([3, 3]),
    }
    with pytest.raises(TypeError, match="pass state_fn"):
        list(episode_transitions([dict_ep]))
    fn = lambda o: (int(o["pos"]), bool(o["key"]))  # noqa: E731
    assert list(episode_transitions([dict_ep], state_fn=fn)) == [
        ((0, False), 3, (1, False)), ((1, False), 3, (2, True))
    ]


def test_from_episodes_graph_argument():
    G = transition_graph([(0, 1, 1)])
    out = from_episodes([{"observations": [0, 1, 0], "actions": [1, 0]}], graph=G)
    assert out is G
    assert triple_counts(G) == {(0, 1, 1): 2, (1, 0, 0): 1}
    bad = [{"observations": [0, 1], "actions": [1]}, {"observations": [0], "actions": [1]}]
    with pytest.raises(ValueError, match="episode 1"):
        from_episodes(bad, graph=G)
    assert triple_counts(G) == {(0, 1, 1): 2, (1, 0, 0): 1}


@pytest.mark.parametrize(
    "episode, error, match",
    [
        ({"observations": [0, 1], "actions": [1, 1]}, ValueError, "one entry more"),
        ({"observations": [0, 1, 2], "actions": [1, 1], "terminations": [True, False]},
         ValueError, r"terminations\[0\] is true before the last step"),
        ({"observations": [0, 1, 2], "actions": [1, 1], "truncations": [False]},
         ValueError, "truncations must have one entry per action"),
        ({"observations": [0, 1]}, TypeError, "has no 'actions'"),
        ({"id": 7, "observations": [{}, {}], "actions": [1]}, TypeError,
         r"episode 0 \(id 7\), step 0: state \{\} is not hashable"),
    ],
)
def test_from_episodes_errors(episode, error, match):
    with pytest.raises(error, match=match):
        from_episodes([episode])


def test_from_episodes_empty():
    with pytest.raises(ValueError, match="no transition"):
        from_episodes([])


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_minari_dataset(tmp_path, monkeypatch):
    """A tiny Minari data set created locally (nothing downloaded) loads as it is."""
    minari = pytest.importorskip("minari")
    gym = pytest.importorskip("gymnasium")
    from minari.data_collector import EpisodeBuffer

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.action_space.seed(0)
    buffers, steps = [], 0
    for episode in range(5):
        obs, _ = env.reset(seed=episode)
        record = dict(observations=[obs], actions=[], rewards=[], terminations=[],
                      truncations=[])
        done = False
        while not done:
            action = env.action_space.sample()
            obs, reward, terminated, truncated, _ = env.step(action)
            for key, value in zip(
                ["observations", "actions", "rewards", "terminations", "truncations"],
                [obs, action, reward, terminated, truncated],
            ):
                record[key].append(value)
            done = terminated or truncated
            steps += 1
        buffers.append(EpisodeBuffer(id=episode, infos={}, **record))
    # (Minari's DataCollector would need jax; building the buffers directly does not.)
    minari.create_dataset_from_buffers(
        "ogahc/frozenlake-random-v0", buffers, env=env, eval_env=env,
        algorithm_name="random", author="ogahc_nx tests", data_format="arrow",
    )
    dataset = minari.load_dataset("ogahc/frozenlake-random-v0")
    assert dataset.total_steps == steps
    G = from_episodes(dataset)
    assert sum(triple_counts(G).values()) == steps
    assert all(type(s) is int for s in G)
    P = env.unwrapped.P
    for s, a, t in triple_counts(G):
        assert [succ for _, succ, _, _ in P[s][a]] == [t]
    env.close()
