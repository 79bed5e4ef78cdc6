"""One-hot observations: the index of the one, and a clear error naming a row that is not one-hot."""
import json

import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.observations import one_hot_index, one_hot_indices, state_extractor

from cli_helpers import read_csv, run_cli
from io_files import write_csv, write_jsonl

K = 9  # a ring of 9 states


def ring_walk(n, seed):
    rng = np.random.default_rng(seed)
    s, rows = 0, []
    for _ in range(n):
        a = int(rng.integers(0, 2))
        t = (s + (1 if a else -1)) % K
        rows.append((s, a, t))
        s = t
    return rows


def one_hot_log(path, rows, write=write_csv):
    eye = np.eye(K, dtype=int).tolist()
    header = [f"s{i}" for i in range(K)] + ["action"] + [f"n{i}" for i in range(K)]
    return write(path, header, [eye[s] + [a] + eye[t] for s, a, t in rows])


COLUMNS = ["--state", *[f"s{i}" for i in range(K)], "--next-state", *[f"n{i}" for i in range(K)]]


def test_indices_and_index_agree_with_argmax():
    rng = np.random.default_rng(0)
    idx = rng.integers(0, 7, 50)
    rows = np.eye(7)[idx]
    assert one_hot_indices(rows).tolist() == idx.tolist()
    assert [one_hot_index(r) for r in rows] == idx.tolist()
    assert one_hot_indices(rows.astype(bool)).tolist() == idx.tolist()


@pytest.mark.parametrize("row", [[0, 0, 0], [1, 1, 0], [0, 2, 0], [0.5, 0.5, 0], [1, 0, -1]])
def test_rows_that_are_not_one_hot(row):
    rows = np.array([[1, 0, 0], [0, 1, 0], row, [0, 0, 1]], dtype=float)
    with pytest.raises(ox.ParameterError, match="observations row 2 is not one-hot"):
        one_hot_indices(rows)
    with pytest.raises(ox.ParameterError, match="is not one-hot"):
        one_hot_index(row)


def test_state_extractor_one_hot_after_state_key():
    f = state_extractor(state_key="grid", one_hot=True)
    assert f({"grid": np.array([0, 0, 1, 0]), "t": 3}) == 2
    with pytest.raises(ox.ParameterError, match="one_hot must be True or False"):
        state_extractor(one_hot="yes")


@pytest.mark.parametrize("write, ext", [(write_csv, "csv"), (write_jsonl, "jsonl")])
def test_cli_one_hot_is_the_log_of_indices(tmp_path, capsys, write, ext):
    rows = ring_walk(2000, seed=1)
    one_hot_log(tmp_path / f"hot.{ext}", rows, write)
    write_csv(tmp_path / "plain.csv", ["state", "action", "next_state"], rows)
    code, out, err = run_cli(["analyse", str(tmp_path / f"hot.{ext}"), *COLUMNS, "--one-hot",
                              "--n-clusters", "3", "--out", str(tmp_path / "hot"), "--no-plot"],
                             capsys)
    assert code == 0, err
    assert "one-hot index" in out
    code, _, err = run_cli(["analyse", str(tmp_path / "plain.csv"), "--n-clusters", "3",
                            "--out", str(tmp_path / "plain"), "--no-plot"], capsys)
    assert code == 0, err
    hot, plain = read_csv(tmp_path / "hot" / "partition.csv"), read_csv(tmp_path / "plain" / "partition.csv")
    assert list(hot[0]) == ["state", "cluster"] and hot == plain
    summary = json.loads((tmp_path / "hot" / "summary.json").read_text())
    assert summary["abstraction"]["one_hot"] is True and summary["counts"]["states"] == K


def test_cli_a_row_that_is_not_one_hot_is_one_line_naming_it(tmp_path, capsys):
    rows = ring_walk(50, seed=2)
    path = one_hot_log(tmp_path / "hot.csv", rows)
    lines = path.read_text().splitlines()
    fields = lines[7].split(",")  # line 8 of the file: its next state gets a second one
    fields[K + 1 + (rows[6][2] + 1) % K] = "1"
    lines[7] = ",".join(fields)
    path.write_text("\n".join(lines) + "\n")
    code, _, err = run_cli(["analyse", str(path), *COLUMNS, "--one-hot", "--out",
                            str(tmp_path / "out"), "--no-plot"], capsys)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "hot.csv, line 8: --one-hot: the observation (" in err and "is not one-hot" in err


def test_cli_one_hot_of_a_single_column_says_what_to_do(tmp_path, capsys):
    path = write_csv(tmp_path / "log.csv", ["state", "action", "next_state"], ring_walk(20, 3))
    code, _, err = run_cli(["analyse", str(path), "--one-hot", "--out", str(tmp_path / "o"),
                            "--no-plot"], capsys)
    assert code == 2 and err.count("\n") == 1
    assert ("log.csv, line 2, column 'state': --one-hot: the observation 0 is a single value, "
            "not a one-hot vector") in err


def test_from_episodes_one_hot():
    from types import SimpleNamespace

    eye = np.eye(4)
    ep = SimpleNamespace(observations={"grid": eye[[0, 1, 2, 3]], "t": np.arange(4)},
                         actions=[1, 1, 1], terminations=[False, False, True])
    G = ox.from_episodes([ep], state_key="grid", one_hot=True)
    assert sorted(G.edges()) == [(0, 1), (1, 2), (2, 3)] and G.graph["terminal_states"] == {3}


def test_recorder_one_hot_frozenlake():
    gym = pytest.importorskip("gymnasium")

    class OneHot(gym.ObservationWrapper):
        def __init__(self, env):
            super().__init__(env)
            self.observation_space = gym.spaces.Box(0, 1, (env.observation_space.n,), np.float32)

        def observation(self, obs):
            return np.eye(self.observation_space.shape[0], dtype=np.float32)[obs]

    plain = ox.TransitionRecorder(gym.make("FrozenLake-v1"))
    hot = ox.TransitionRecorder(OneHot(gym.make("FrozenLake-v1")), one_hot=True)
    for rec in (plain, hot):
        rec.reset(seed=0)
        rec.action_space.seed(0)
        for _ in range(500):
            _, _, term, trunc, _ = rec.step(rec.action_space.sample())
            if term or trunc:
                rec.reset()
    assert sorted(hot.graph.edges(data="action_counts")) == sorted(plain.graph.edges(data="action_counts"))
