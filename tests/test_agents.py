"""The two-level agent: intra-option updates by hand, skills on the maze, a seeded run."""
import numpy as np
import pytest

import ogahc_nx.agents as agents
from ogahc_nx.agents import HierarchicalAgent, PredefinedSkills, SkillOption, run_multitask, true_transition_graph
from ogahc_nx.envs import FourRoomMaze
from ogahc_nx.skills import SkillPrototype

LEFT, RIGHT = 0, 1
#: A chain 0 - 1 - 2; moving off an end leaves the state unchanged.
CHAIN = [[0, 1], [0, 2], [1, 2]]


def to_two():
    """Terminal-state skill: reach 2 from {0, 1}."""
    return SkillPrototype("terminal", (0,), frozenset({0, 1}), frozenset({2}), frozenset({0, 1, 2}), -100.0, 2)


@pytest.fixture
def chain_agent():
    agent = HierarchicalAgent(3, 2, alpha=0.5, gamma=0.9, beta=0.01, seed=0)
    assert agent.set_skills({"to 2": to_two()}) == 1
    return agent


def test_availability(chain_agent):
    assert chain_agent.n_options == 2
    assert [chain_agent.available_options(s) for s in range(3)] == [[0, 1], [0, 1], [0]]


def test_intra_option_updates_by_hand(chain_agent):
    agent = chain_agent
    skill = agent.skills[0]
    # 1) 1 --right--> 2, the goal. Every target is r = -1; alpha = 0.5.
    agent.learn(0, 1, RIGHT, -1.0, 2, True)
    assert agent.prototype_q[0, 1].tolist() == [0.0, -0.5]
    assert skill.q[1] == [0.0, -0.5]
    assert agent.upper_q[0, 1].tolist() == [-0.5, -0.5]
    # 2) 0 --right--> 1. Prototype: -1 + 0.9 * max(0, -0.5) = -1.
    #    Upper, prototype: U = 0.99 * Q_U(1, o0) + 0.01 * max_o Q_U(1, o) = -0.5,
    #    target -1 + 0.9 * -0.5 = -1.45, new value 0.5 * -1.45 = -0.725.
    #    Skill: 1 is in I, so it continues: -1 + 0.9 * max Q_o(1, .) = -1 -> -0.5;
    #    upper: U = Q_U(1, o1) = -0.5 -> -0.725 as well.
    agent.learn(0, 0, RIGHT, -1.0, 1, False)
    assert agent.prototype_q[0, 0].tolist() == [0.0, -0.5]
    assert skill.q[0] == [0.0, -0.5]
    assert agent.upper_q[0, 0].tolist() == pytest.approx([-0.725, -0.725])
    # 3) 0 --left--> 0 (a wall): targets use the values before the update.
    #    Q_U: -0.725 + 0.5 * (-1 + 0.9 * -0.725 + 0.725) = -1.18875 for both options.
    agent.learn(0, 0, LEFT, -1.0, 0, False)
    assert agent.prototype_q[0, 0].tolist() == [-0.5, -0.5]
    assert skill.q[0] == [-0.5, -0.5]
    assert agent.upper_q[0, 0].tolist() == pytest.approx([-1.18875, -1.18875])
    # 4) 1 --right--> 2 without the episode ending. Neither greedy policy in 1 picks
    #    "right" (Q(1, .) = [0, -0.5]), so no option value changes; both action values
    #    move towards -1 (the skill terminates in its target, the prototype's
    #    max Q(2, .) is 0): -0.5 + 0.5 * (-1 + 0.5) = -0.75.
    agent.learn(0, 1, RIGHT, -1.0, 2, False)
    assert agent.prototype_q[0, 1].tolist() == [0.0, -0.75]
    assert skill.q[1] == [0.0, -0.75]
    assert agent.upper_q[0, 1].tolist() == [-0.5, -0.5]
    # other tasks are untouched, the skill is shared between tasks
    agent2 = HierarchicalAgent(3, 2, n_tasks=2, alpha=0.5, gamma=0.9)
    agent2.set_skills({"to 2": to_two()})
    agent2.learn(1, 1, RIGHT, -1.0, 2, True)
    assert agent2.prototype_q[0].tolist() == [[0.0, 0.0]] * 3
    assert agent2.upper_q[1, 1].tolist() == [-0.5, -0.5]
    assert agent2.skills[0].q[1] == [0.0, -0.5]


def test_penalty_for_leaving_the_region():
    agent = HierarchicalAgent(3, 2, alpha=0.5, gamma=0.9)
    to_zero = SkillPrototype("terminal", (0,), frozenset({1}), frozenset({0}), frozenset({0, 1}), -100.0, 0)
    agent.set_skills({"to 0": to_zero})
    agent.learn(0, 1, RIGHT, -1.0, 2, False)
    assert agent.skills[0].q[1] == [0.0, 0.5 * -101.0]
    # the upper level learns from the external reward; option 1 terminated in 2,
    # where only the prototype option is available (Q_U = 0)
    assert agent.upper_q[0, 1].tolist() == [-0.5, -0.5]


def test_skills_never_disappear_and_forget_failures_on_a_new_objective(chain_agent):
    agent = chain_agent
    agent.learn(0, 0, RIGHT, -1.0, 1, False)
    learnt = [row[:] for row in agent.skills[0].q]
    upper = agent.upper_q.copy()
    # the same prototype again (an equal object): nothing is forgotten
    assert agent.set_skills({"to 2": to_two()}) == 0
    assert agent.skills[0].q == learnt
    smaller = SkillPrototype("terminal", (0,), frozenset({1}), frozenset({2}), frozenset({1, 2}), -100.0, 2)
    assert agent.set_skills({"to 2": smaller}) == 0
    assert agent.skills[0].q[0] == learnt[0]  # what was learnt is kept ...
    assert (agent.upper_q == upper).all()  # the option and its values stay
    assert agent.available_options(0) == [0]
    assert agent.set_skills({}) == 0 and agent.n_options == 2
    agent.learn(0, 1, RIGHT, -1.0, 2, False)  # 1 -right-> 2: the successor is now known
    agent.skills[0].q[1][RIGHT] = -101.0  # ... except values learnt from a failure
    agent.skills[0].q[1][LEFT] = -101.0  # (never tried: successor unknown, kept)
    agent.set_skills({"to 2": to_two()})
    assert agent.skills[0].q[1][RIGHT] == 0.0 and agent.skills[0].q[0] == learnt[0]
    assert agent.skills[0].q[1][LEFT] == -101.0


def test_a_changed_skill_forgets_only_failures_that_now_stay_inside():
    """Chain 0 - 1 - 2 - 3: region {0, 1} grows to {0, 1, 2}; 1 -> 2 now stays inside,
    2 -> 3 still leaves, 0 -left-> 0 (a bump) stays inside and was no failure."""
    agent = HierarchicalAgent(4, 2, alpha=1.0, seed=0)
    first = SkillPrototype("terminal", (0,), frozenset({0, 1, 2}), frozenset({9}), frozenset({0, 1}), -100.0, 9)
    agent.set_skills({"k": first})
    for s, a, t in [(1, RIGHT, 2), (2, RIGHT, 3), (0, LEFT, 0)]:
        agent.learn(0, s, a, -1.0, t, False)
    q = agent.skills[0].q
    assert q[1][RIGHT] <= -100 and q[2][RIGHT] <= -100 and q[0][LEFT] > -100
    before = [row[:] for row in q]
    later = SkillPrototype("terminal", (0,), frozenset({0, 1, 2}), frozenset({9}), frozenset({0, 1, 2}), -100.0, 9)
    agent.set_skills({"k": later})
    assert q[1][RIGHT] == 0.0  # its successor 2 is inside the new region
    assert q[2][RIGHT] == before[2][RIGHT]  # 3 is still outside: the exit stays known
    assert q[0] == before[0]


@pytest.mark.parametrize("n_tasks", [1, 3])
def test_new_option_values_start_from_the_prototype_option(n_tasks):
    agent = HierarchicalAgent(3, 2, n_tasks=n_tasks, alpha=0.5, gamma=0.9, seed=0)
    for k in range(n_tasks):
        for s, a, t in [(0, RIGHT, 1), (1, RIGHT, 2), (0, LEFT, 0)]:
            agent.learn(k, s, a, -1.0 - k, t, t == 2)
    prototype = agent.upper_q[:, :, 0].copy()
    assert (prototype[:, :2] < 0).all()  # learnt in states 0 and 1
    only_one = SkillPrototype("terminal", (0,), frozenset({1}), frozenset({2}), frozenset({1, 2}), -100.0, 2)
    agent.set_skills({"to 2": only_one})
    U = agent.upper_q
    assert U[:, 1, 1].tolist() == prototype[:, 1].tolist()  # new pair: the prototype's value
    assert U[:, 0, 1].tolist() == U[:, 2, 1].tolist() == [0.0] * n_tasks  # not available
    agent.learn(0, 1, RIGHT, -1.0, 2, True)  # the skill learns in state 1
    learnt = agent.upper_q[0, 1, 1]
    agent.set_skills({"to 2": to_two()})  # the initiation set grows by state 0
    U = agent.upper_q
    assert U[:, 0, 1].tolist() == U[:, 0, 0].tolist() and U[0, 1, 1] == learnt
    # the paper-silent alternative: every new pair starts at q_init
    other = HierarchicalAgent(3, 2, n_tasks=n_tasks, option_init="q_init", seed=0)
    other.learn(0, 1, RIGHT, -1.0, 2, True)
    other.set_skills({"to 2": to_two()})
    assert other.upper_q[0, 1].tolist() == [-1.0, 0.0]
    with pytest.raises(ValueError, match="option_init"):
        HierarchicalAgent(3, 2, option_init="zero")


def test_changed_skill_is_not_trapped_by_an_old_penalty():
    # Chain 0 - 1 - 2 - 3. First the skill's region is {0, 1}: moving 1 -> 2 leaves it
    # (penalty). Then the region grows to {0, 1, 2, 3} with target 3: the once-penalised
    # move is now the way to the target, and a greedy skill must still find it.
    chain = [[0, 1], [0, 2], [1, 3], [2, 3]]
    agent = HierarchicalAgent(4, 2, seed=0)
    first = SkillPrototype("terminal", (0,), frozenset({0, 1}), frozenset({9}), frozenset({0, 1}), -100.0, 9)
    agent.set_skills({"k": first})
    for _ in range(5):
        agent.learn(0, 1, RIGHT, -1.0, 2, False)
    assert agent.skills[0].q[1][RIGHT] < -100
    later = SkillPrototype("terminal", (0,), frozenset({0, 1, 2}), frozenset({3}), frozenset({0, 1, 2, 3}), -100.0, 3)
    agent.set_skills({"k": later})
    skill = agent.skills[0]
    s, steps = 0, 0
    while skill.initiation[s] and steps < 200:
        a = max(range(2), key=lambda i: (skill.q[s][i], i))
        s2 = chain[s][a]
        agent.learn(0, s, a, -1.0, s2, s2 == 3)
        s, steps = s2, steps + 1
    assert s == 3 and steps < 200


def test_episode_on_chain_is_optimal_after_learning():
    agent = HierarchicalAgent(3, 2, seed=3)
    agent.set_skills({"to 2": to_two()})
    lengths = [agent.run_episode(CHAIN, 0, 0, 2)[1] for _ in range(20)]
    assert lengths[-1] == 2
    assert agent.run_episode(CHAIN, 0, 0, 2) == (-2.0, 2)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"n_states": 0}, "n_states"), ({"gamma": 1.5}, "gamma"), ({"alpha": 0.0}, "alpha"), ({"beta": -0.1}, "beta")],
)
def test_bad_parameters(kwargs, match):
    args = {"n_states": 3, "n_actions": 2, **kwargs}
    with pytest.raises(ValueError, match=match):
        HierarchicalAgent(**args)


def test_set_skills_needs_a_mapping(chain_agent):
    with pytest.raises(TypeError, match="skills must be a mapping"):
        chain_agent.set_skills([to_two()])


# --------------------------------------------------------------------------- the maze
@pytest.fixture(scope="module")
def maze():
    return FourRoomMaze()


@pytest.fixture(scope="module")
def maze_skills(maze):
    partition = [frozenset(maze.encode_state(s) for s in room) for room in maze.ground_truth]
    goals = sorted({int(g) for g in maze.task_goal})
    return PredefinedSkills(true_transition_graph(maze), partition, terminal_states=goals).skills


def test_maze_skill_pseudo_rewards_and_termination(maze, maze_skills):
    enc = maze.encode_state
    kinds = [p.kind for p in maze_skills.values()]
    assert kinds.count("bottleneck") == 4 and kinds.count("terminal") == 4
    # the skill for the door between the top rooms, (6, 12)
    [(key, door)] = [(k, p) for k, p in maze_skills.items() if p.kind == "bottleneck" and enc((6, 12)) in p.target]
    assert door.target == {enc((6, 12)), enc((6, 13))}
    option = SkillOption(key, door, maze.n_states, maze.n_actions)
    assert option.termination(enc((3, 3))) == 0.0  # inside the top-left room
    assert option.termination(enc((3, 20))) == 0.0  # inside the top-right room
    assert option.termination(enc((6, 12))) == 1.0  # reached the bottleneck
    assert option.termination(enc((18, 3))) == 1.0  # bottom-left room: not in I
    assert option.pseudo_reward(-1.0, enc((6, 12))) == -1.0
    assert option.pseudo_reward(-1.0, enc((3, 4))) == -1.0
    # the top-left room's south door (12, 6) belongs to that room; A* adds the states
    # with a transition into the room, (13, 6); one step further leaves the region
    assert option.termination(enc((12, 6))) == 0.0
    assert option.termination(enc((13, 6))) == 0.0
    assert option.termination(enc((14, 6))) == 1.0
    assert option.pseudo_reward(-1.0, enc((13, 6))) == -1.0
    assert option.pseudo_reward(-1.0, enc((14, 6))) == -101.0
    # terminal-state skill for the special state (6, 6): from its room only
    [term] = [p for p in maze_skills.values() if p.kind == "terminal" and p.terminal_state == enc((6, 6))]
    t = SkillOption("t", term, maze.n_states, maze.n_actions)
    assert t.termination(enc((6, 6))) == 1.0 and t.termination(enc((6, 5))) == 0.0
    assert t.pseudo_reward(-1.0, enc((6, 6))) == -1.0


def test_maze_skill_reaches_its_door(maze, maze_skills):
    """A door skill learnt by intra-option Q-learning walks to the door."""
    enc = maze.encode_state
    [(key, door)] = [(k, p) for k, p in maze_skills.items() if p.kind == "bottleneck" and enc((6, 12)) in p.target]
    agent = HierarchicalAgent(maze.n_states, maze.n_actions, seed=0)
    agent.set_skills({key: door})
    table = maze.next_state.tolist()
    for _ in range(30):  # the prototype option explores; the skill learns off-policy
        agent.run_episode(table, 0, enc((6, 6)), enc((6, 12)))
    skill = agent.skills[0]
    s, steps = enc((6, 6)), 0
    while skill.initiation[s] and steps < 50:
        s = table[s][int(np.argmax(skill.q[s]))]
        steps += 1
    assert s == enc((6, 12)) and steps == 6


def test_predefined_beats_no_skills():
    """A real seeded experiment: 150 episodes, two seeds per strategy."""
    none = [run_multitask("none", seed=seed, n_episodes=150)["mean_reward"] for seed in (0, 1)]
    predefined = [run_multitask("predefined", seed=seed, n_episodes=150)["mean_reward"] for seed in (0, 1)]
    assert np.mean(predefined) > np.mean(none) + 100
    assert min(predefined) > max(none)


def test_run_is_deterministic_per_seed():
    a = run_multitask("predefined", seed=7, n_episodes=20)
    b = run_multitask("predefined", seed=7, n_episodes=20)
    c = run_multitask("predefined", seed=8, n_episodes=20)
    for key in ("episode_rewards", "tasks", "n_skills"):
        np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(a["tasks"], c["tasks"])


def test_run_result_shape():
    r = run_multitask("none", seed=0, n_episodes=3)
    assert r["strategy"] == "none" and r["n_episodes"] == 3 and r["truncated"] == 0
    assert r["episode_rewards"].dtype == np.float64 and r["episode_lengths"].dtype == np.int64
    assert r["total_steps"] == int(r["episode_lengths"].sum()) == -int(r["episode_rewards"].sum())
    assert r["n_skills"].tolist() == [0, 0, 0] and r["skill_events"] == []
    with pytest.raises(ValueError, match="n_episodes"):
        run_multitask("none", n_episodes=0)
    with pytest.raises(ValueError, match="unknown strategy"):
        run_multitask("betweenness", n_episodes=1)


def test_public_names():
    """``__all__`` is the union of the submodules' and names only what exists."""
    expected = {"HierarchicalAgent", "SkillOption", "make_discovery", "run_multitask", "LGPDiscovery"}
    assert expected <= set(agents.__all__) and len(agents.__all__) == len(set(agents.__all__))
    for name in agents.__all__:
        assert hasattr(agents, name), name
    assert "_OGAHCStandIn" not in vars(agents.discovery)
    assert type(agents.OGAHCDiscovery().clusterer).__name__ == "OGAHC"


def test_run_episode_slips_at_the_rate_of_the_maze():
    """The agent's fast stepping path slips as FourRoomMaze.step does: 1 - p + p/4."""
    import random

    # one state per action outcome: from 0, action a leads to a + 1; the goal is 1
    next_state = [[1, 2, 3, 4]] + [[0, 0, 0, 0]] * 4
    agent = HierarchicalAgent(5, 4, seed=0)
    agent._qp[0] = [1.0, 0.0, 0.0, 0.0]  # always chooses action 0 in state 0
    env_random = random.Random(3).random
    n, p, reached = 4000, 0.3, 0
    for _ in range(n):
        agent._qp[0] = [1.0, 0.0, 0.0, 0.0]
        total, steps = agent.run_episode(next_state, 0, 0, 1, max_steps=1, slip=p, env_random=env_random)
        reached += agent._succ[0][0] == 1
    rate = 1 - p + p / 4
    assert abs(reached / n - rate) <= 4 * (rate * (1 - rate) / n) ** 0.5
    with pytest.raises(ValueError, match="env_random"):
        agent.run_episode(next_state, 0, 0, 1, slip=0.1)


def test_run_multitask_on_a_slippery_maze_is_seeded():
    a = run_multitask("none", seed=2, n_episodes=3, env=FourRoomMaze(slip=0.2))
    b = run_multitask("none", seed=2, n_episodes=3, env=FourRoomMaze(slip=0.2))
    c = run_multitask("none", seed=2, n_episodes=3)
    assert a["slip"] == 0.2 and c["slip"] == 0.0
    assert a["episode_lengths"].tolist() == b["episode_lengths"].tolist() != c["episode_lengths"].tolist()
