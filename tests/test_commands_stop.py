"""``ogahc-nx analyse`` and the stop: psi auto by default, the summary's stop and
degenerate fields, profile.png, --refine and --compare."""
import json
import os

import pytest

from cli_helpers import run_cli, two_rooms as shared_two_rooms, write_grid_log


def two_rooms(side=8):
    return shared_two_rooms(side)


def analyse(tmp_path, capsys, log, *extra, name="out"):
    out = tmp_path / name
    code, stdout, err = run_cli(["analyse", str(log), "--state", "x", "y", "--next-state",
                                 "next_x", "next_y", "--out", str(out), *extra], capsys)
    assert code == 0, err
    return out, stdout, json.loads((out / "summary.json").read_text())


def test_auto_is_the_offline_default_and_says_why(tmp_path, capsys):
    log = write_grid_log(tmp_path / "rooms.csv", two_rooms())
    out, stdout, summary = analyse(tmp_path, capsys, log)
    assert summary["parameters"]["psi"] == "auto"
    assert summary["counts"]["clusters"] == 2
    stop = summary["stop"]
    assert stop["rule"] == "auto" and stop["method"] == "door-ratio" and stop["found"]
    assert stop["n_clusters"] == 2 and stop["door_ratio"] < stop["threshold"]
    assert stop["candidates"][0]["n_clusters"] == 2
    assert summary["degenerate"] is None
    assert "profile.png" in os.listdir(out)
    assert "stop         auto: 2 clusters" in stdout


def test_a_fixed_psi_reports_what_auto_would_give(tmp_path, capsys):
    log = write_grid_log(tmp_path / "rooms.csv", two_rooms())
    _, stdout, summary = analyse(tmp_path, capsys, log, "--psi", "-0.075", "--no-plot")
    assert summary["stop"]["rule"] == "psi" and summary["stop"]["psi"] == -0.075
    assert summary["stop"]["auto"]["n_clusters"] == 2
    assert "would give 2 clusters" in stdout


def test_a_degenerate_answer_is_said_with_the_levels_that_change_it(tmp_path, capsys):
    log = write_grid_log(tmp_path / "rooms.csv", two_rooms())
    # psi = 0 merges every connected pair: one cluster
    _, stdout, summary = analyse(tmp_path, capsys, log, "--psi", "0", "--no-plot")
    assert summary["counts"]["clusters"] == 1
    assert summary["degenerate"]["kind"] == "one cluster"
    assert any("2 clusters" in s for s in summary["degenerate"]["suggestions"])
    line = next(x for x in stdout.splitlines() if x.startswith("degenerate"))
    assert "one cluster" in line and "gives 2 clusters" in line
    assert "--psi " in line or "--n-clusters " in line  # the option that gives it


def test_an_open_room_is_one_cluster_without_a_degenerate_warning_from_auto(tmp_path, capsys):
    log = write_grid_log(tmp_path / "open.csv", {(r, c) for r in range(30) for c in range(30)})
    _, stdout, summary = analyse(tmp_path, capsys, log, "--no-plot", "--betweenness-k", "0")
    assert summary["counts"]["clusters"] == 1
    assert not summary["stop"]["found"]
    assert "auto: no door" in stdout
    assert summary["degenerate"]["kind"] == "one cluster"  # said, with the best levels


def test_compare_and_refine(tmp_path, capsys):
    log = write_grid_log(tmp_path / "rooms.csv", two_rooms())
    _, stdout, summary = analyse(tmp_path, capsys, log, "--no-plot", "--refine",
                                 "--compare", "louvain,greedy_modularity")
    assert summary["parameters"]["refine"] is True
    assert summary["parameters"]["compare"] == ["louvain", "greedy_modularity"]
    rows = summary["partition_baselines"]
    assert [r["method"] for r in rows] == ["louvain", "greedy_modularity"]
    assert all(r["n_clusters"] >= 1 and -1 <= r["ari"] <= 1 for r in rows)
    assert stdout.count("\ncompare      ") == 2


@pytest.mark.parametrize("extra, message", [
    (["--compare", "kmeans"], "unknown community method 'kmeans'"),
    (["--refine", "--online-every", "10"], "refine applies to offline clustering"),
    (["--refine", "--criterion", "m", "--psi", "1"], "refine needs criterion 'ncut'"),
    (["--psi", "automatic"], "not a number"),
])
def test_bad_stop_options_are_one_line(tmp_path, capsys, extra, message):
    log = write_grid_log(tmp_path / "rooms.csv", two_rooms(4))
    code, _, err = run_cli(["analyse", str(log), "--state", "x", "y", "--next-state", "next_x",
                            "next_y", "--out", str(tmp_path / "o"), *extra], capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
