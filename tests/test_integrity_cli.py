"""Hostile-input cases of ``ogahc-nx analyse`` options: each one line and exit 2, or a note.

Regression tests of the second integrity round (options, columns, defaults, messages).
"""
import json

import pytest

from ogahc_nx.analysis import demo_log_path

from cli_helpers import read_csv, run_cli

DEMO = [demo_log_path(), "--state", "x", "y", "--next-state", "next_x", "next_y"]


def one_line_error(code, err, *needles):
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err


# -- the M criterion's own default psi -----------------------------------------------------


def test_criterion_m_merges_with_its_default_psi(tmp_path, capsys):
    out = tmp_path / "m"
    code, stdout, err = run_cli(["analyse", *DEMO, "--criterion", "m", "--no-plot",
                                 "--betweenness-k", "0", "--out", str(out)], capsys)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["parameters"]["psi"] == 50.0
    assert 1 < summary["counts"]["clusters"] < summary["counts"]["states"]
    assert "psi 50" in stdout
