"""End-to-end tests of ``ogahc-nx analyse``: files, online options, Gymnasium runs."""
import os

import pytest

from ogahc_nx.analysis import (
    demo_log_path,
)

from cli_helpers import TABLES, check_tables, read_csv, run_cli


def test_analyse_shipped_log_matches_demo(tmp_path, capsys):
    args = ["analyse", demo_log_path(), "--state", "x", "y", "--next-state", "next_x", "next_y",
            "--no-plot"]
    code, stdout, err = run_cli(args + ["--out", str(tmp_path / "a")], capsys)
    assert code == 0, err
    assert sorted(os.listdir(tmp_path / "a")) == sorted(TABLES + ["summary.json"])
    _, summary = check_tables(tmp_path / "a")
    assert "accordance" not in stdout and "ground_truth" not in summary
    assert summary["counts"]["clusters"] == 7
    code, _, err = run_cli(["demo", "--no-plot", "--out", str(tmp_path / "d")], capsys)
    assert code == 0, err
    for name in ["partition.csv", "bottlenecks.csv"]:
        assert (tmp_path / "a" / name).read_text() == (tmp_path / "d" / name).read_text()
    plain = read_csv(tmp_path / "a" / "betweenness.csv")
    with_truth = read_csv(tmp_path / "d" / "betweenness.csv")  # adds is_true, distance_to_true
    assert [{k: r[k] for k in plain[0]} for r in with_truth] == plain
    assert set(with_truth[0]) - set(plain[0]) == {"is_true", "distance_to_true"}


def test_analyse_online_options(tmp_path, capsys):
    out = tmp_path / "online"
    code, stdout, err = run_cli(
        ["analyse", demo_log_path(), "--state", "x", "y", "--next-state", "next_x", "next_y",
         "--online-every", "5000", "--betweenness-k", "50", "--seed", "3", "--out", str(out)],
        capsys,
    )
    assert code == 0, err
    assert {"online.csv", "online.png"} <= set(os.listdir(out))
    rows = read_csv(out / "online.csv")
    assert [int(r["n_transitions"]) for r in rows] == [5000, 10000, 15000, 20000]
    _, summary = check_tables(out)
    assert summary["parameters"]["rho"] == 1 and summary["parameters"]["online_every"] == 5000
    assert summary["parameters"]["betweenness"] == "sampled from 50 of 400 source states (seed 3)"
    assert summary["parameters"]["seed"] == 3 and summary["parameters"]["betweenness_k"] == 50
    assert "online" in stdout and "sampled" in stdout


def test_analyse_gymnasium_run(tmp_path, capsys):
    pytest.importorskip("gymnasium")
    out = tmp_path / "lake"
    argv = ["analyse", "--env", "FrozenLake-v1", "--steps", "3000", "--seed", "0",
            "--online-every", "1000", "--out", str(out)]
    code, stdout, err = run_cli(argv, capsys)
    assert code == 0, err
    assert sorted(os.listdir(out)) == sorted(
        TABLES + ["online.csv", "summary.json", "partition.png", "clusters.png", "online.png"]
    )
    partition, summary = check_tables(out)
    assert list(partition[0]) == ["state", "row", "col", "cluster"]
    for r in partition:  # FrozenLake's 4 x 4 map: state = 4 * row + col
        assert int(r["state"]) == 4 * int(r["row"]) + int(r["col"])
    assert summary["source"]["env"] == "FrozenLake-v1" and summary["counts"]["transitions"] == 3000
    assert len(read_csv(out / "online.csv")) == 3
    assert "FrozenLake-v1" in stdout
    # seeded: the same run again gives the same tables
    code, _, err = run_cli(argv[:-1] + [str(tmp_path / "again")], capsys)
    assert code == 0, err
    for name in TABLES + ["online.csv"]:
        if name == "online.csv":  # seconds differ
            strip = lambda rows: [{k: v for k, v in r.items() if k != "seconds"} for r in rows]  # noqa: E731
            assert strip(read_csv(out / name)) == strip(read_csv(tmp_path / "again" / name))
        else:
            assert (out / name).read_text() == (tmp_path / "again" / name).read_text()


def test_episode_rows_and_n_clusters(tmp_path, capsys):
    log = tmp_path / "steps.csv"
    rows = ["episode,state,action"]
    for ep in range(3):  # walks along a corridor 0..9 and back
        path = list(range(10)) + list(range(8, -1, -1))
        rows += [f"{ep},{s},{'r' if t < 9 else 'l'}" for t, s in enumerate(path)]
    log.write_text("\n".join(rows) + "\n")
    out = tmp_path / "out"
    code, stdout, err = run_cli(
        ["analyse", str(log), "--episode", "episode", "--n-clusters", "2", "--out", str(out),
         "--no-plot"], capsys)
    assert code == 0, err
    partition, summary = check_tables(out)
    assert list(partition[0]) == ["state", "cluster"]
    assert summary["counts"] == {**summary["counts"], "states": 10, "clusters": 2,
                                 "transitions": 54, "bottleneck_pairs": 1}
