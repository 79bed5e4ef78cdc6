"""End-to-end tests of ``ogahc-nx analyse`` and ``ogahc-nx demo``."""
import csv
import json
import os
import re
import subprocess
import sys

import pytest

from ogahc_nx.analysis import plots
from ogahc_nx.analysis import (
    DEMO_COLUMNS,
    analyse_transitions,
    demo_ground_truth,
    demo_log_path,
    write_demo_log,
    write_outputs,
)
from ogahc_nx.cli import main

TABLES = ["partition.csv", "bottlenecks.csv", "betweenness.csv"]


def run_cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exit:  # argparse errors
        code = exit.code
    out, err = capsys.readouterr()
    return code, out, err


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def check_tables(out):
    """The tables agree with each other; return (partition rows, summary)."""
    partition = read_csv(out / "partition.csv")
    summary = json.loads((out / "summary.json").read_text())
    assert len(partition) == summary["counts"]["states"]
    state_cols = [c for c in partition[0] if c not in ("cluster", "row", "col")]
    key = lambda row: tuple(row[c] for c in state_cols)  # noqa: E731
    cluster_of = {key(r): int(r["cluster"]) for r in partition}
    assert len(set(cluster_of.values())) == summary["counts"]["clusters"]

    boundary = read_csv(out / "bottlenecks.csv")
    assert {key(r) for r in boundary} == set(boundary and {key(r) for r in boundary})
    assert len({key(r) for r in boundary}) == summary["counts"]["boundary_states"]
    for r in boundary:
        i, j, c = int(r["cluster_i"]), int(r["cluster_j"]), int(r["cluster"])
        assert i < j and c in (i, j) and cluster_of[key(r)] == c

    maxima = read_csv(out / "betweenness.csv")
    assert [int(r["rank"]) for r in maxima] == list(range(1, len(maxima) + 1))
    scores = [float(r["score"]) for r in maxima]
    assert scores == sorted(scores, reverse=True)
    on_boundary = {key(r) for r in boundary}
    for r in maxima:
        assert (r["is_boundary"] == "True") == (key(r) in on_boundary)
        assert (r["distance_to_boundary"] == "0") == (key(r) in on_boundary)
    assert summary["comparison"]["n_overlap"] == sum(r["is_boundary"] == "True" for r in maxima)
    return partition, summary


def test_demo_end_to_end(tmp_path, capsys):
    out = tmp_path / "ogahc-demo"
    code, stdout, err = run_cli(["demo", "--out", str(out)], capsys)
    assert code == 0, err
    assert sorted(os.listdir(out)) == sorted(TABLES + ["summary.json", "partition.png"])
    assert (out / "partition.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    partition, summary = check_tables(out)
    assert list(partition[0]) == ["x", "y", "cluster"] and len(partition) == 400
    assert summary["counts"]["transitions"] == 20000
    assert summary["parameters"]["psi"] == -0.075 and summary["parameters"]["rho"] == 0
    assert summary["parameters"]["betweenness"] == "exact"
    assert summary["ground_truth"]["accordance"] > 0.95
    assert summary["ground_truth"]["recall_boundary"] > 0.9
    assert summary["files"] == TABLES + ["partition.png", "summary.json"]
    assert summary["ogahc_nx_version"]
    # printed: the equivalent command, the summary, clusters and their boundaries
    assert "--state x y --next-state next_x next_y" in stdout
    for word in ("states", "clusters", "bottlenecks", "betweenness", "accordance", "time"):
        assert word in stdout
    assert "bottleneck boundaries" in stdout
    pairs = [line for line in stdout.splitlines() if re.match(r"  \d+-\d+: .+ \| .+", line)]
    assert len(pairs) == summary["counts"]["bottleneck_pairs"]
    assert err == ""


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
    assert summary["parameters"]["betweenness"] == "sampled from 50 of 400 source states"
    assert "online" in stdout and "sampled" in stdout


def test_analyse_gymnasium_run(tmp_path, capsys):
    pytest.importorskip("gymnasium")
    out = tmp_path / "lake"
    argv = ["analyse", "--env", "FrozenLake-v1", "--steps", "3000", "--seed", "0",
            "--online-every", "1000", "--out", str(out)]
    code, stdout, err = run_cli(argv, capsys)
    assert code == 0, err
    assert sorted(os.listdir(out)) == sorted(
        TABLES + ["online.csv", "summary.json", "partition.png", "online.png"]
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


def test_out_directory_keeps_other_files(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "online.csv").write_text("stale")
    (out / "partition.png").write_text("stale")
    code, _, err = run_cli(["demo", "--no-plot", "--out", str(out)], capsys)
    assert code == 0, err
    assert sorted(os.listdir(out)) == sorted(TABLES + ["summary.json", "notes.txt"])
    assert (out / "notes.txt").read_text() == "mine"
    assert os.listdir(tmp_path) == ["out"]  # no temporary directory left


def test_failed_write_leaves_outputs_untouched(tmp_path, monkeypatch):
    moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    result = analyse_transitions(moves, n_clusters=2)
    out = tmp_path / "out"
    assert write_outputs(result, out, plot=False) == TABLES + ["summary.json"]
    before = {p: (out / p).read_bytes() for p in os.listdir(out)}

    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(plots, "plot_partition", broken)
    with pytest.raises(RuntimeError):
        write_outputs(analyse_transitions(moves, n_clusters=3), out)
    assert {p: (out / p).read_bytes() for p in os.listdir(out)} == before
    with pytest.raises(RuntimeError):
        write_outputs(result, tmp_path / "new")
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_shipped_log_is_reproducible(tmp_path):
    path = tmp_path / "log.csv"
    assert write_demo_log(path) == 20000
    with open(demo_log_path(), "rb") as f:
        assert path.read_bytes() == f.read()
    assert os.path.getsize(demo_log_path()) < 500_000
    assert sorted(DEMO_COLUMNS) == ["action", "next_state", "state"]
    assert len(demo_ground_truth()) == 7


@pytest.mark.parametrize("argv, message", [
    (["analyse", "{missing}", "--out", "{out}"], "no such file"),
    (["analyse", "{log}", "--state", "x", "--out", "{out}"], "'x'"),
    (["analyse", "{log}", "--psi", "nan", "--out", "{out}"], "NaN"),
    (["analyse", "{log}", "--psi", "abc", "--out", "{out}"], "--psi"),
    (["analyse", "{log}", "--psi", "-0.1", "--n-clusters", "3", "--out", "{out}"], "exactly one of psi"),
    (["analyse", "--env", "NoSuchEnv-v0", "--steps", "10", "--out", "{out}"], "NoSuchEnv"),
    (["analyse", "--out", "{out}"], "PATH or --env"),
    (["analyse", "{log}", "--env", "FrozenLake-v1", "--out", "{out}"], "PATH or --env"),
    (["analyse", "{log}"], "--out"),
    (["analyse", "{log}", "--online-every", "0", "--out", "{out}"], "--online-every"),
    (["analyse", "{log}", "--n-clusters", "2", "--online-every", "5", "--out", "{out}"],
     "cannot be used with online_every"),
    (["analyse", "{log}", "--out", "{file}"], "not a directory"),
    (["demo", "--psi", "x"], "--psi"),
])
def test_user_errors(tmp_path, capsys, argv, message):
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,r,1\n1,l,0\n")
    (tmp_path / "file").write_text("")
    subst = {"{missing}": str(tmp_path / "missing.csv"), "{log}": str(log),
             "{out}": str(tmp_path / "out"), "{file}": str(tmp_path / "file")}
    code, stdout, err = run_cli([subst.get(a, a) for a in argv], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_user_error_from_the_console_script(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "ogahc_nx.cli", "analyse", str(tmp_path / "missing.csv"),
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "missing.csv" in proc.stderr
