"""``ogahc-nx analyse`` on real logs: continuous observations, dict observations, environment
options, terminal states, Minari data sets, and the errors that name the option."""
import csv
import json
import os

import numpy as np
import pytest

from cli_helpers import check_tables, read_csv, run_cli

gym = pytest.importorskip("gymnasium")


def test_continuous_rooms_with_a_grid(tmp_path, capsys):
    out = tmp_path / "rooms"
    code, stdout, err = run_cli(["analyse", "--env", "ogahc_nx/ContinuousRooms-v0", "--cell-size", "0.05",
                                 "--repeat-action", "5", "--steps", "40000", "--seed", "0",
                                 "--betweenness-k", "0", "--out", str(out)], capsys)
    assert code == 0, err
    partition, summary = check_tables(out)
    assert list(partition[0]) == ["state_0", "state_1", "cluster"]
    assert summary["counts"]["clusters"] == 4
    assert summary["abstraction"]["state"] == {"kind": "grid", "cell_size": [0.05], "origin": [0.0]}
    assert summary["abstraction"]["self_loops"] == "drop" and summary["abstraction"]["self_loops_dropped"] > 0
    assert summary["source"]["repeat_action"] == 5
    assert "clusters.png" in summary["files"] and (out / "clusters.png").stat().st_size > 0
    # the four rooms: the quadrants of the square (cells of 0.05, walls at 0.5)
    from collections import Counter

    quad = {}
    for row in partition:
        x, y = int(row["state_0"]), int(row["state_1"])
        quad.setdefault((x >= 10, y >= 10), Counter())[row["cluster"]] += 1
    majority = [c.most_common(1)[0] for c in quad.values()]
    assert len({label for label, _ in majority}) == 4
    assert all(n >= 0.95 * sum(c.values()) for (_, n), c in zip(majority, quad.values()))
    assert "abstraction  grid cells of 0.05" in stdout and "clusters:\n  0:" in stdout


def test_continuous_log_file_with_kmeans(tmp_path, capsys):
    from ogahc_nx.envs import ContinuousRooms

    ep = ContinuousRooms(step=0.01).random_walk(40_000, seed=1)
    path = tmp_path / "walk.csv"
    obs, acts = ep["observations"], ep["actions"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x", "y", "action", "next_x", "next_y"])
        for t in range(len(acts)):
            w.writerow([obs[t, 0], obs[t, 1], "move", obs[t + 1, 0], obs[t + 1, 1]])
    out = tmp_path / "km"
    code, stdout, err = run_cli(["analyse", str(path), "--state", "x", "y", "--next-state", "next_x",
                                 "next_y", "--kmeans", "400", "--seed", "0", "--betweenness-k", "0",
                                 "--no-plot", "--out", str(out)], capsys)
    assert code == 0, err
    partition, summary = check_tables(out)
    assert summary["counts"]["clusters"] == 4
    assert summary["abstraction"]["state"]["kind"] == "kmeans"
    assert list(partition[0]) == ["state", "cluster"] and len(partition) == 400


def test_frozenlake_8x8_terminal_states(tmp_path, capsys):
    out = tmp_path / "lake"
    code, stdout, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--env-kwargs", "map_name=8x8",
                                 "is_slippery=false", "--steps", "20000", "--seed", "0",
                                 "--betweenness-k", "0", "--out", str(out)], capsys)
    assert code == 0, err
    env = gym.make("FrozenLake-v1", map_name="8x8", is_slippery=False)
    letters = np.asarray(env.unwrapped.desc).astype(str).ravel()
    terminal = {i for i, c in enumerate(letters) if c in "HG"}
    partition, summary = check_tables(out)
    assert summary["source"]["env_kwargs"] == {"map_name": "8x8", "is_slippery": False}
    assert summary["parameters"]["terminal"] == "attach"
    assert 0 < summary["counts"]["terminal_states"] <= len(terminal)
    boundary = {int(r["state"]) for r in read_csv(out / "bottlenecks.csv")}
    assert not boundary & terminal  # entering a hole is not crossing a door
    assert "terminal states (left out of the clustering" in stdout


def test_dict_observations_need_a_state_option(tmp_path, capsys):
    from ogahc_nx.envs.gym_envs import ContinuousRoomsEnv  # noqa: F401  (registers)

    code, _, err = run_cli(["analyse", "--env", "MountainCar-v0", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--cell-size" in err and "--kmeans" in err
    code, _, err = run_cli(["analyse", "--env", "MountainCar-v0", "--state-key", "observation",
                            "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "'observation' needs a Dict observation space" in err and "state" in err
    code, _, err = run_cli(["analyse", "--env", "MountainCar-v0", "--state-dims", "0", "3",
                            "--cell-size", "0.1", "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--state-dims must index the 2 components" in err and "[0, 3]" in err
    code, _, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--env-kwargs", "8x8",
                            "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "KEY=VALUE" in err
    code, _, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--cell-size", "1", "--kmeans", "3",
                            "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "--cell-size or --kmeans" in err
    code, _, err = run_cli(["analyse", "--env", "FrozenLake-v1", "--action-subset", "7",
                            "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "outside the action space" in err
    assert not os.path.exists(tmp_path / "x")


def test_minigrid_by_state_attr(tmp_path, capsys):
    pytest.importorskip("minigrid")
    out = tmp_path / "mg"
    code, stdout, err = run_cli(["analyse", "--env", "minigrid:MiniGrid-Empty-5x5-v0", "--steps", "300",
                                 "--out", str(out), "--no-plot"], capsys)
    assert code == 2 and "--state-key" in err and "--state-attr" in err
    code, stdout, err = run_cli(["analyse", "--env", "minigrid:MiniGrid-Empty-5x5-v0", "--state-attr",
                                 "agent_pos", "--reset-seed", "0", "--action-subset", "0", "1", "2",
                                 "--steps", "500", "--seed", "0", "--out", str(out), "--no-plot"], capsys)
    assert code == 0, err
    partition, summary = check_tables(out)
    assert list(partition[0]) == ["state_0", "state_1", "cluster"]
    assert {(int(r["state_0"]), int(r["state_1"])) for r in partition} <= {
        (x, y) for x in range(1, 4) for y in range(1, 4)}
    assert summary["source"]["action_subset"] == [0, 1, 2] and summary["source"]["reset_seed"] == 0


def test_terminal_states_of_a_log_file(tmp_path, capsys):
    path = tmp_path / "log.csv"
    rows = [(0, 1, 1), (1, 1, 2), (2, 1, 9), (0, 1, 1), (1, 1, 9)] * 5
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["state", "action", "next_state"])
        w.writerows(rows)
    out = tmp_path / "t"
    code, stdout, err = run_cli(["analyse", str(path), "--terminal-states", "9", "--no-plot",
                                 "--out", str(out)], capsys)
    assert code == 0, err
    _, summary = check_tables(out)
    assert summary["counts"]["terminal_states"] == 1
    code, stdout, err = run_cli(["analyse", str(path), "--terminal-states", "last", "--no-plot",
                                 "--out", str(out)], capsys)
    assert code == 0, err
    assert json.loads((out / "summary.json").read_text())["counts"]["terminal_states"] == 1


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_minari_by_id(tmp_path, capsys, monkeypatch):
    pytest.importorskip("minari")
    from test_io_minari import make_dataset

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "store"))
    steps = make_dataset("ogahc/rooms-random-v0", gym.make("ogahc_nx/ContinuousRooms-v0"),
                         n_episodes=2, max_steps=3000)
    out = tmp_path / "m"
    code, stdout, err = run_cli(["analyse", "--minari", "ogahc/rooms-random-v0", "--cell-size", "0.1",
                                 "--betweenness-k", "0", "--no-plot", "--out", str(out)], capsys)
    assert code == 0, err
    _, summary = check_tables(out)
    assert summary["source"]["minari"] == "ogahc/rooms-random-v0" and summary["source"]["steps"] == steps
    assert "Minari data set ogahc/rooms-random-v0" in stdout
    code, _, err = run_cli(["analyse", "--minari", "ogahc/nothing-v0", "--out", str(out)], capsys)
    assert code == 2 and "minari download ogahc/nothing-v0" in err


def test_unregistered_id_hints_at_module_form():
    from ogahc_nx.analysis.recording import _module_hint

    assert _module_hint("NoSuchPackage-v0") == ""
    assert _module_hint("minigrid:MiniGrid-FourRooms-v0") == ""
    pytest.importorskip("minigrid")
    assert "try minigrid:MiniGrid-FourRooms-v0" in _module_hint("MiniGrid-FourRooms-v0")
