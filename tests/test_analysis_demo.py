"""Tests of ogahc_nx.analysis.demo: the example log shipped with the package."""
import os

from ogahc_nx.analysis import (
    DEMO_COLUMNS,
    demo_ground_truth,
    demo_log_path,
    write_demo_log,
)


def test_shipped_log_is_reproducible(tmp_path):
    path = tmp_path / "log.csv"
    assert write_demo_log(path) == 20000
    with open(demo_log_path(), "rb") as f:
        assert path.read_bytes() == f.read()
    assert os.path.getsize(demo_log_path()) < 500_000
    assert sorted(DEMO_COLUMNS) == ["action", "next_state", "state"]
    assert len(demo_ground_truth()) == 7
