"""Tests of ogahc_nx.recorder.TransitionRecorder on Gymnasium's toy-text environments."""
from collections import Counter

import networkx as nx
import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from ogahc_nx.recorder import TransitionRecorder  # noqa: E402


def triple_counts(G):
    return {
        (s, a, t): n for s, t, ac in G.edges(data="action_counts") for a, n in ac.items()
    }


def run_random_policy(env, steps, seed):
    """Run a seeded random policy; return the (s, a, s') seen and the episode count."""
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    seen, episodes = [], 1
    for _ in range(steps):
        action = env.action_space.sample()
        next_obs, _, terminated, truncated, _ = env.step(action)
        seen.append((int(obs), int(action), int(next_obs)))
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset()
            episodes += 1
    return seen, episodes


@pytest.mark.parametrize(
    "env_id, kwargs, deterministic",
    [
        ("FrozenLake-v1", {"is_slippery": False}, True),
        ("FrozenLake-v1", {"is_slippery": True}, False),
        ("CliffWalking-v1", {}, True),
    ],
)
def test_recorded_graph_matches_the_model(env_id, kwargs, deterministic):
    steps = 3000
    env = TransitionRecorder(gym.make(env_id, **kwargs))
    seen, episodes = run_random_policy(env, steps, seed=0)
    G, P = env.graph, env.unwrapped.P
    counts = triple_counts(G)
    assert sum(counts.values()) == steps == env.num_transitions
    assert env.episode_count == episodes
    assert sum(sum(ac.values()) for _, ac in G.nodes(data="action_counts")) == steps
    assert counts == dict(Counter(seen))
    assert all(type(s) is int for s in G)
    assert all(type(a) is int for a in G.graph["actions"])
    for (s, a, t), n in counts.items():
        model = {succ: p for p, succ, _, _ in P[s][a]}
        assert model.get(t, 0) > 0, (s, a, t)
        if deterministic:
            assert [succ for p, succ, _, _ in P[s][a] if p > 0] == [t]
    # No transition leaves a terminal state: the agent always reset after it.
    terminal = {t for s in P for a in P[s] for _, t, _, done in P[s][a] if done}
    assert not any(s in terminal for s, _, _ in counts)
    if not deterministic:  # slippery: some (s, a) went to several successors
        assert any(len([t for (s2, a2, t) in counts if (s2, a2) == (s, a)]) > 1
                   for s, a, _ in counts)
    env.close()


def test_no_transition_across_reset():
    env = TransitionRecorder(gym.make("FrozenLake-v1", is_slippery=False))
    env.reset(seed=0)
    env.step(2)  # 0 -> 1
    env.reset(seed=0)  # back to 0, but 1 -> 0 was not a transition
    env.step(1)  # 0 -> 4
    assert triple_counts(env.graph) == {(0, 2, 1): 1, (0, 1, 4): 1}
    assert env.episode_count == 2


def test_truncated_step_is_recorded():
    env = TransitionRecorder(gym.make("FrozenLake-v1", is_slippery=False,
                                      max_episode_steps=2))
    env.reset(seed=0)
    env.step(0)  # left at 0: stays
    *_, truncated, _ = env.step(2)
    assert truncated
    assert triple_counts(env.graph) == {(0, 0, 0): 1, (0, 2, 1): 1}


class Clusterer:
    def __init__(self):
        self.seen = []

    def observe(self, s, a, s_next):
        self.seen.append((s, a, s_next))


def test_clusterer_is_fed():
    clusterer = Clusterer()
    env = TransitionRecorder(gym.make("CliffWalking-v1"), clusterer)
    seen, _ = run_random_policy(env, 200, seed=1)
    assert clusterer.seen == seen
    assert env.graph is None
    both = TransitionRecorder(gym.make("CliffWalking-v1"), Clusterer(), graph=nx.DiGraph())
    seen, _ = run_random_policy(both, 50, seed=1)
    assert both.clusterer.seen == seen
    assert sum(triple_counts(both.graph).values()) == 50


def test_state_fn_and_array_observations():
    base = gym.make("FrozenLake-v1", is_slippery=False)
    # An observation wrapper giving (row, col) arrays.
    grid = gym.wrappers.TransformObservation(
        base, lambda s: np.array(divmod(int(s), 4)),
        gym.spaces.Box(0, 3, shape=(2,), dtype=np.int64),
    )
    env = TransitionRecorder(grid)
    env.reset(seed=0)
    env.step(2)
    assert triple_counts(env.graph) == {((0, 0), 2, (0, 1)): 1}
    env = TransitionRecorder(grid, state_fn=lambda o: int(o[0] * 4 + o[1]))
    env.reset(seed=0)
    env.step(1)
    assert triple_counts(env.graph) == {(0, 1, 4): 1}


def test_into_a_given_graph_and_taxi():
    G = nx.DiGraph()
    env = TransitionRecorder(gym.make("Taxi-v4"), graph=G)
    assert env.graph is G
    _, _ = run_random_policy(env, 300, seed=2)
    P = env.unwrapped.P
    for s, a, t in triple_counts(G):
        assert [succ for _, succ, _, _ in P[s][a]] == [t]


def test_argument_errors():
    env = gym.make("FrozenLake-v1")
    with pytest.raises(TypeError, match="clusterer must have a method observe"):
        TransitionRecorder(env, object())
    with pytest.raises(TypeError, match="state_fn must be callable"):
        TransitionRecorder(env, state_fn=3)
    with pytest.raises(TypeError, match="graph must be a networkx.DiGraph"):
        TransitionRecorder(env, graph={})
    bad = TransitionRecorder(env, state_fn=lambda o: [o])
    with pytest.raises(TypeError, match="state_fn must return a hashable state"):
        bad.reset(seed=0)


def test_constructor_args_are_recorded():
    env = TransitionRecorder(gym.make("FrozenLake-v1"), state_fn=int)
    assert env._saved_kwargs == {
        "clusterer": None, "state_fn": int, "graph": None, "state_key": None, "dims": None,
        "state_attr": None, "abstraction": None, "action_abstraction": "auto",
        "self_loops": None, "one_hot": False,
    }


# --------------------------------------------------------------------------------------
# state extraction: state_key, dims, state_attr, abstractions, self-loops, terminal states
# --------------------------------------------------------------------------------------


class DictWalk(gym.Env):
    """A 1-D walk on 0..4 whose observation is a dict {"pos": Discrete, "noise": Box}."""

    def __init__(self):
        self.observation_space = gym.spaces.Dict(
            {"pos": gym.spaces.Discrete(5), "noise": gym.spaces.Box(0, 1, (3,))})
        self.action_space = gym.spaces.Discrete(2)
        self.pos = 0

    def _obs(self):
        return {"pos": np.int64(self.pos), "noise": self.np_random.uniform(0, 1, 3)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = 0
        return self._obs(), {}

    def step(self, action):
        self.pos = int(np.clip(self.pos + (1 if action else -1), 0, 4))
        return self._obs(), 0.0, self.pos == 4, False, {}


def walk(env, actions, seed=0):
    env.reset(seed=seed)
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return env


def test_state_key_reads_one_entry_of_a_dict_observation():
    env = walk(TransitionRecorder(DictWalk(), state_key="pos"), [1, 1, 0, 1, 1, 1])
    assert triple_counts(env.graph) == {(0, 1, 1): 1, (1, 1, 2): 2, (2, 0, 1): 1, (2, 1, 3): 1,
                                        (3, 1, 4): 1}
    assert env.terminal_states == {4} == env.graph.graph["terminal_states"]
    with pytest.raises(TypeError, match="observations are dictionaries.*state_key"):
        walk(TransitionRecorder(DictWalk()), [1])


def test_state_attr_reads_the_environment():
    env = walk(TransitionRecorder(DictWalk(), state_attr="pos"), [1, 0, 1])
    assert sorted(env.graph.edges) == [(0, 1), (1, 0)]
    assert all(type(s) is int for s in env.graph)
    with pytest.raises(ValueError, match="state_attr='agent_pos'.*no such attribute"):
        walk(TransitionRecorder(DictWalk(), state_attr="agent_pos"), [1])


def test_options_that_do_not_fit_the_space_are_named():
    with pytest.raises(ValueError, match="state_key='observation' needs a Dict observation space"):
        TransitionRecorder(gym.make("MountainCar-v0"), state_key="observation")
    with pytest.raises(ValueError, match=r"state_key='pos2' is not a key.*\['noise', 'pos'\]"):
        TransitionRecorder(DictWalk(), state_key="pos2")
    with pytest.raises(ValueError, match=r"dims must index the 2 components of the observation \(0 \.\. 1\), got \[2\]"):
        TransitionRecorder(gym.make("MountainCar-v0"), dims=[2])
    with pytest.raises(ValueError, match="dims needs a 1-D Box"):
        TransitionRecorder(DictWalk(), dims=[0])
    with pytest.raises(ValueError, match="not fitted"):
        TransitionRecorder(gym.make("MountainCar-v0"), abstraction=__import__("ogahc_nx").KMeansAbstraction(3))


def test_grid_abstraction_of_mountain_car_drops_self_loops_by_default():
    import ogahc_nx as ox

    grid = ox.GridAbstraction([0.1, 0.01])
    env = gym.make("MountainCar-v0")
    rec = TransitionRecorder(env, abstraction=grid)
    keep = TransitionRecorder(gym.make("MountainCar-v0"), abstraction=grid, self_loops="keep")
    raw = TransitionRecorder(gym.make("MountainCar-v0"), dims=[0])
    rng = np.random.default_rng(0)
    actions = [int(a) for a in rng.integers(3, size=500)]
    for r in (rec, keep, raw):
        walk(r, actions)
    assert keep.num_transitions == 500
    assert rec.num_transitions + rec.num_self_loops_dropped == 500
    assert rec.num_self_loops_dropped > 0
    assert all(s != t for s, t in rec.graph.edges)
    assert triple_counts(rec.graph) == {k: n for k, n in triple_counts(keep.graph).items() if k[0] != k[2]}
    assert all(isinstance(s, tuple) and len(s) == 2 and all(type(c) is int for c in s) for s in rec.graph)
    assert all(isinstance(s, tuple) and len(s) == 1 for s in raw.graph)  # dims keeps the position


def test_continuous_actions_get_one_label_by_default():
    import ogahc_nx as ox

    rec = TransitionRecorder(gym.make("MountainCarContinuous-v0"), abstraction=ox.GridAbstraction([0.05, 0.005]))
    rec.action_space.seed(0)
    walk(rec, [rec.action_space.sample() for _ in range(300)])
    assert rec.graph.graph["actions"] == {0}
    signs = TransitionRecorder(gym.make("MountainCarContinuous-v0"), abstraction=ox.GridAbstraction([0.05, 0.005]),
                               action_abstraction="sign")
    walk(signs, [np.array([x], dtype=np.float32) for x in (-0.5, 0.5) * 100])
    assert signs.graph.graph["actions"] <= {(-1,), (1,)}


def test_minigrid_agent_pos():
    pytest.importorskip("minigrid")
    rec = TransitionRecorder(gym.make("MiniGrid-FourRooms-v0"), state_attr="agent_pos")
    rng = np.random.default_rng(0)
    rec.reset(seed=0)
    for _ in range(300):
        _, _, terminated, truncated, _ = rec.step(int(rng.integers(3)))
        if terminated or truncated:
            rec.reset(seed=0)
    grid = rec.unwrapped.grid
    assert len(rec.graph) > 5
    for s in rec.graph:
        assert isinstance(s, tuple) and all(type(c) is int for c in s)
        cell = grid.get(*s)
        assert cell is None or cell.can_overlap()
