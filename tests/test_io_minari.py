"""Minari data sets by id (created locally, nothing downloaded) and the state options of from_episodes."""
import numpy as np
import pytest

import ogahc_nx as ox


def triple_counts(G):
    return {(s, a, t): n for s, t, ac in G.edges(data="action_counts") for a, n in ac.items()}


def test_from_episodes_state_key_dims_abstraction_and_terminal_states():
    obs = {"pos": np.array([[0.1, 5.0], [0.6, 5.0], [1.2, 5.0], [1.3, 5.0]]),
           "mission": np.array(["go", "go", "go", "go"])}
    ep = {"observations": obs, "actions": np.array([[0.5], [0.6], [0.1]]),
          "terminations": np.array([False, False, True])}
    G = ox.from_episodes([ep], state_key="pos", dims=[0], abstraction=ox.GridAbstraction(0.5))
    assert triple_counts(G) == {((0,), 0, (1,)): 1, ((1,), 0, (2,)): 1}  # (2,)->(2,) dropped
    assert G.graph["terminal_states"] == {(2,)}
    kept = ox.from_episodes([ep], state_key="pos", dims=[0], abstraction=ox.GridAbstraction(0.5),
                            self_loops="keep", action_abstraction="sign")
    assert triple_counts(kept)[((2,), (1,), (2,))] == 1
    km = ox.KMeansAbstraction(2, seed=0)
    G = ox.from_episodes([ep], state_key="pos", abstraction=km)
    assert km.centers_ is not None and set(G) == {0, 1}
    with pytest.raises(ox.errors.ParameterError, match="state_key='position' is not a key"):
        ox.from_episodes([ep], state_key="position")
    with pytest.raises(ox.errors.ParameterError, match=r"dims must index the 2 components.*got \[5\]"):
        ox.from_episodes([ep], state_key="pos", dims=[5])


minari = pytest.importorskip("minari")
gym = pytest.importorskip("gymnasium")


def make_dataset(dataset_id, env, n_episodes=4, max_steps=200, seed=0):
    from minari.data_collector import EpisodeBuffer

    env.action_space.seed(seed)
    buffers, steps = [], 0
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=seed + episode)
        record = dict(observations=[obs], actions=[], rewards=[], terminations=[], truncations=[])
        for t in range(max_steps):
            action = env.action_space.sample()
            obs, reward, terminated, truncated, _ = env.step(action)
            truncated = truncated or t == max_steps - 1
            for key, value in zip(["observations", "actions", "rewards", "terminations", "truncations"],
                                  [obs, action, reward, terminated, truncated]):
                record[key].append(value)
            steps += 1
            if terminated or truncated:
                break
        buffers.append(EpisodeBuffer(id=episode, infos={}, **record))
    minari.create_dataset_from_buffers(dataset_id, buffers, env=env, algorithm_name="random",
                                       author="ogahc_nx tests", data_format="arrow")
    return steps


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_read_minari_by_id(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    env = gym.make("FrozenLake-v1", is_slippery=False)
    steps = make_dataset("ogahc/lake-random-v0", env)
    G = ox.read_minari("ogahc/lake-random-v0")
    assert sum(triple_counts(G).values()) == steps
    assert G.graph["actions"] == {0, 1, 2, 3}
    assert G.graph["source"]["minari"] == "ogahc/lake-random-v0"
    holes_and_goal = {i for i, c in enumerate(np.asarray(env.unwrapped.desc).astype(str).ravel()) if c in "HG"}
    assert G.graph["terminal_states"] and G.graph["terminal_states"] <= holes_and_goal
    # episodes are never joined: no transition leaves a terminal state
    assert not any(s in G.graph["terminal_states"] for s, _, _ in triple_counts(G))
    assert ox.read_minari("ogahc/lake-random").graph["source"]["minari"] == "ogahc/lake-random-v0"


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_read_minari_continuous_with_an_abstraction(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    make_dataset("ogahc/car-random-v0", gym.make("MountainCarContinuous-v0"), n_episodes=2)
    G = ox.read_minari("ogahc/car-random-v0", abstraction=ox.GridAbstraction([0.05, 0.005]))
    assert G.graph["actions"] == {0}
    assert all(isinstance(s, tuple) and len(s) == 2 for s in G)
    assert all(s != t for s, t in G.edges)


def test_a_dataset_that_is_not_local_names_minari_download(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "empty"))
    with pytest.raises(ox.errors.InputError, match="minari download D4RL/pointmaze/umaze-v2"):
        ox.read_minari("D4RL/pointmaze/umaze-v2")
