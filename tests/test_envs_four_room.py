import itertools
from importlib import resources

import networkx as nx
import pytest

from ogahc_nx.envs import FourRoomMaze, read_maze_layout

try:
    import gymnasium
except ImportError:  # the gym extra is optional
    gymnasium = None

needs_gym = pytest.mark.skipif(gymnasium is None, reason="needs the gym extra")

DOORWAYS = ((6, 12), (12, 6), (12, 18), (18, 12))
SPECIALS = ((6, 6), (6, 18), (18, 6), (18, 18))
SMALL = """\
#######
#1.#..#
#.....#
#..#.2#
#######
"""


@pytest.fixture(scope="module")
def maze():
    return FourRoomMaze()


def test_packaged_layout(maze):
    text = resources.files("ogahc_nx").joinpath("data", "four_room_maze_23x23.txt").read_text()
    rows = text.splitlines()
    assert maze.shape == (25, 25)
    assert maze.n_states == len(maze.floor) == 488
    assert maze.floor == [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch != "#"]
    assert maze.special_states == SPECIALS
    assert [rows[r][c] for r, c in maze.special_states] == ["1", "2", "3", "4"]
    assert maze.doorways == DOORWAYS
    assert all(rows[r][c] == "." for r, c in DOORWAYS)


def test_rooms_and_ground_truth(maze):
    assert [len(room) for room in maze.rooms] == [121] * 4
    corners = [(1, 1), (1, 13), (13, 1), (13, 13)]
    for room, (r0, c0) in zip(maze.rooms, corners):
        assert room == {(r, c) for r in range(r0, r0 + 11) for c in range(c0, c0 + 11)}
    assert [len(c) for c in maze.ground_truth] == [123, 122, 122, 121]
    assert [len(c) for c in FourRoomMaze(doorway_room="last").ground_truth] == [121, 122, 122, 123]
    separate = FourRoomMaze(doorway_room="separate").ground_truth
    assert separate[:4] == maze.rooms and separate[4:] == [frozenset([d]) for d in DOORWAYS]
    for room_choice in ("first", "last", "separate"):
        gt = FourRoomMaze(doorway_room=room_choice).ground_truth
        assert sum(map(len, gt)) == 488 and set().union(*gt) == set(maze.floor)
        assert all(nx.is_connected(maze.connectivity_graph.subgraph(c)) for c in gt)
    # the doorways are the bottlenecks: without them the floor falls apart into the rooms
    H = maze.connectivity_graph.copy()
    H.remove_nodes_from(maze.doorways)
    assert sorted(map(frozenset, nx.connected_components(H)), key=min) == maze.rooms
    with pytest.raises(ValueError, match="doorway_room"):
        FourRoomMaze(doorway_room="middle")


def test_tasks(maze):
    assert maze.n_tasks == len(maze.tasks) == 12
    assert set(maze.tasks) == set(itertools.permutations(SPECIALS, 2))
    assert maze.tasks[0] == (SPECIALS[0], SPECIALS[1])
    assert [maze.floor[i] for i in maze.task_start] == [s for s, _ in maze.tasks]
    assert [maze.floor[i] for i in maze.task_goal] == [t for _, t in maze.tasks]


def test_walls_block_and_moves_are_deterministic(maze):
    cells = set(maze.floor)
    for s, (r, c) in enumerate(maze.floor):
        for a, (dr, dc) in enumerate(maze.actions):
            target = (r + dr, c + dc)
            assert maze.floor[maze.next_state[s, a]] == (target if target in cells else (r, c))
    assert maze.successor((1, 1), 0) == (1, 1)  # outer wall above
    assert maze.successor((5, 11), 3) == (5, 11)  # inner wall to the right
    assert maze.successor((6, 11), 3) == (6, 12)  # into the doorway
    assert maze.successor((6, 12), (0, 1)) == (6, 13)
    assert maze.connectivity_graph.number_of_edges() == sum(
        1 for s in range(488) for a in range(4) if maze.next_state[s, a] != s
    ) // 2


def test_episode_along_a_shortest_path(maze):
    task = 3  # (6, 18) -> (6, 6): through the doorway (6, 12)
    assert maze.reset(seed=0, task=task) == ((6, 18), task)
    path = nx.shortest_path(maze.connectivity_graph, (6, 18), (6, 6))
    total = 0.0
    for here, there in zip(path, path[1:]):
        a = maze.actions.index((there[0] - here[0], there[1] - here[1]))
        state, reward, terminated = maze.step(a)
        total += reward
        assert state == there and terminated == (there == (6, 6))
    assert total == -12 and (6, 12) in path
    with pytest.raises(RuntimeError, match="reset"):
        maze.step(0)
    for bad in (-1, 12, 2.0, True):
        with pytest.raises(ValueError, match="task"):
            maze.reset(task=bad)
    maze.reset(task=0)
    with pytest.raises(ValueError, match="action"):
        maze.step(4)


def test_random_tasks_cover_all_and_are_seeded():
    maze = FourRoomMaze()
    maze.reset(seed=1)
    drawn = [maze.reset()[1] for _ in range(300)]
    assert set(drawn) == set(range(12))
    maze.reset(seed=1)
    assert [maze.reset()[1] for _ in range(300)] == drawn


def test_encoding(maze):
    assert all(maze.encode_state(maze.decode_state(i)) == i for i in range(488))
    assert maze.encode_state((1, 1)) == 0 and maze.encode_state((23, 23)) == 487
    for bad in ((0, 0), (12, 12), (30, 1), "a"):
        with pytest.raises(ValueError, match="state"):
            maze.encode_state(bad)
    with pytest.raises(ValueError, match="index"):
        maze.decode_state(488)


def test_custom_layout_from_string_and_path(tmp_path):
    maze = FourRoomMaze(SMALL)
    assert maze.n_states == 13 and maze.special_states == ((1, 1), (3, 5))
    assert maze.tasks == (((1, 1), (3, 5)), ((3, 5), (1, 1)))
    assert maze.doorways == ((2, 3),)  # walls above and below, floor left and right
    assert [len(room) for room in maze.rooms] == [6, 6]
    assert [len(c) for c in maze.ground_truth] == [7, 6]
    path = tmp_path / "maze.txt"
    path.write_text(SMALL)
    for layout in (path, str(path)):
        assert FourRoomMaze(layout).floor == maze.floor
    assert FourRoomMaze(SMALL.replace("\n", "  \r\n") + "\n\n").floor == maze.floor


@pytest.mark.parametrize(
    "layout, match",
    [
        ("", "empty"),
        ("\n\n", "empty"),
        ("####\n#1x#\n#2.#\n####", r"line 2, column 3: unexpected character 'x'"),
        ("####\n#12#\n#..\n####", r"line 3 has 3 characters but line 1 has 4"),
        ("#####\n#1.1#\n#.2.#\n#####", r"line 2, column 4: special state '1' appears twice"),
        ("####\n#1.#\n####", r"1 special state"),
        ("#####\n#1#2#\n#####", r"line 2, column 4: floor cell not connected"),
    ],
)
def test_bad_layouts(layout, match):
    with pytest.raises(ValueError, match=match):
        read_maze_layout(layout)
    with pytest.raises(ValueError, match=match):
        FourRoomMaze(layout)


def test_bad_layout_type_and_missing_file(tmp_path):
    with pytest.raises(TypeError, match="layout"):
        FourRoomMaze(42)
    with pytest.raises(FileNotFoundError):
        FourRoomMaze(tmp_path / "missing.txt")


def test_render(maze):
    text = maze.render((1, 1))
    assert text.splitlines()[1].startswith("#A.")
    assert maze.render() == maze.layout


@needs_gym
def test_gymnasium_env_passes_check_env():
    from gymnasium.utils.env_checker import check_env

    from ogahc_nx.envs import FourRoomMazeEnv

    env = gymnasium.make("ogahc_nx/FourRoomMaze-v0").unwrapped
    assert isinstance(env, FourRoomMazeEnv)
    check_env(env)
    assert env.observation_space == gymnasium.spaces.MultiDiscrete([488, 12])
    assert env.action_space == gymnasium.spaces.Discrete(4)
    assert env.P[0][0] == [(1.0, 0, -1.0, False)]


@needs_gym
def test_gymnasium_make_episode_and_options():
    env = gymnasium.make("ogahc_nx/FourRoomMaze-v0", render_mode="ansi")
    maze = env.unwrapped.maze
    obs, info = env.reset(seed=0, options={"task": 5})
    assert obs.tolist() == [maze.task_start[5], 5] and info["task"] == maze.tasks[5]
    start, goal = maze.tasks[5]
    path = nx.shortest_path(maze.connectivity_graph, start, goal)
    for here, there in zip(path, path[1:]):
        a = maze.actions.index((there[0] - here[0], there[1] - here[1]))
        obs, reward, terminated, truncated, info = env.step(a)
        assert info["state"] == there and obs[1] == 5 and reward == -1.0 and not truncated
    assert terminated
    assert "A" in env.render()
    tasks = {int(env.reset(seed=s)[0][1]) for s in range(60)}
    assert tasks == set(range(12))
    assert env.reset(seed=3)[0].tolist() == env.reset(seed=3)[0].tolist()
    env.close()
    env = gymnasium.make("ogahc_nx.envs:ogahc_nx/FourRoomMaze-v0", layout=SMALL)
    assert env.unwrapped.observation_space == gymnasium.spaces.MultiDiscrete([13, 2])
    env.close()


# -- the slippery maze ---------------------------------------------------------------------------
@pytest.mark.parametrize("slip", [0.0, 0.175, 0.5, 1.0])
def test_slip_statistics(slip):
    """With slip p the intended move happens at rate 1 - p + p/4, each other move at p/4."""
    maze = FourRoomMaze(slip=slip)
    centre = SPECIALS[0]  # all four neighbours are floor
    n = 20000
    counts = dict.fromkeys(maze.transition_probabilities(centre, 0), 0)
    maze.reset(seed=1, task=3)  # task 3 starts in SPECIALS[1]: the goal is far away
    for _ in range(n):
        maze._state = maze.encode_state(centre)
        t, _, done = maze.step(0)
        counts[t] += 1
        assert not done
    expected = {maze.successor(centre, 0): 1 - slip + slip / 4}
    for a in range(1, 4):
        expected[maze.successor(centre, a)] = slip / 4
    expected = {t: p for t, p in expected.items() if p > 0}
    assert maze.transition_probabilities(centre, 0) == pytest.approx(expected)
    for t, p in expected.items():
        sd = (p * (1 - p) / n) ** 0.5
        assert abs(counts[t] / n - p) <= 4 * sd + 1e-12, (t, counts[t] / n, p)


def test_slip_is_seeded_and_checked():
    def walk(seed):
        maze = FourRoomMaze(slip=0.3)
        maze.reset(seed=seed, task=0)
        out = []
        for _ in range(50):
            s, _, done = maze.step(0)
            out.append(s)
            if done:
                break
        return out

    assert walk(4) == walk(4) and walk(4) != walk(5)
    assert FourRoomMaze().transition_probabilities((1, 1), 0) == {(1, 1): 1.0}  # a bump
    assert FourRoomMaze(slip=0.2).transition_probabilities((1, 1), 0) == pytest.approx(
        {(1, 1): 0.9, (2, 1): 0.05, (1, 2): 0.05})  # up and left both bump
    assert "slip=0.2" in repr(FourRoomMaze(slip=0.2))
    for bad in (-0.1, 1.5, True, "0.1"):
        with pytest.raises(ValueError, match="slip"):
            FourRoomMaze(slip=bad)


@needs_gym
def test_gymnasium_slippery_maze():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("ogahc_nx/FourRoomMaze-v0", slip=0.4).unwrapped
    check_env(env)
    maze = env.maze
    centre = maze.encode_state(SPECIALS[0])
    assert env.P[centre][0] == [(p, t, -1.0, False) for t, p in maze._successor_probabilities(centre, 0).items()]
    assert sum(p for p, *_ in env.P[centre][0]) == pytest.approx(1.0)
    env.reset(seed=0, options={"task": 3})
    n, up = 10000, int(maze.next_state[centre, 0])
    hits = 0
    for _ in range(n):
        env._state = centre
        obs, *_ = env.step(0)
        hits += int(obs[0]) == up
    p = 1 - 0.4 + 0.1
    assert abs(hits / n - p) <= 4 * (p * (1 - p) / n) ** 0.5
