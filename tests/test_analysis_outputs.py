"""Tests of ogahc_nx.analysis.outputs: the files of an analysis, all or nothing."""
import os

import pytest

from ogahc_nx.analysis import (
    analyse_transitions,
    plots,
    write_outputs,
)

from cli_helpers import TABLES, run_cli


def test_out_directory_keeps_other_files(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "online.csv").write_text("stale")
    (out / "partition.png").write_text("stale")
    (out / "clusters.png").write_text("mine, with the name of an output")
    (out / "summary.json").write_text('{"files": ["online.csv", "partition.png", "summary.json"]}')
    code, _, err = run_cli(["demo", "--no-plot", "--out", str(out)], capsys)
    assert code == 0, err
    # the files of the earlier run (by its summary.json) are removed, no others
    assert sorted(os.listdir(out)) == sorted(TABLES + ["summary.json", "notes.txt", "clusters.png"])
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
