"""End-to-end tests of ``ogahc-nx demo``."""
import os
import re

from cli_helpers import TABLES, check_tables, run_cli


def test_demo_end_to_end(tmp_path, capsys):
    out = tmp_path / "ogahc-demo"
    code, stdout, err = run_cli(["demo", "--out", str(out)], capsys)
    assert code == 0, err
    assert sorted(os.listdir(out)) == sorted(TABLES + ["summary.json", "partition.png", "clusters.png",
                                             "profile.png"])
    assert (out / "partition.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    partition, summary = check_tables(out)
    assert list(partition[0]) == ["x", "y", "cluster"] and len(partition) == 400
    assert summary["counts"]["transitions"] == 20000
    assert summary["parameters"]["psi"] == "auto" and summary["parameters"]["rho"] == 0
    assert summary["stop"]["rule"] == "auto" and summary["stop"]["n_clusters"] == 7
    assert summary["parameters"]["betweenness"] == "exact"
    assert summary["ground_truth"]["accordance"] > 0.95
    assert summary["ground_truth"]["recall_boundary"] > 0.9
    assert summary["files"] == TABLES + ["profile.png", "partition.png", "clusters.png",
                                         "summary.json"]
    assert summary["ogahc_nx_version"]
    # printed: the equivalent command, the summary, clusters and their boundaries
    assert "--state x y --next-state next_x next_y" in stdout
    for word in ("states", "clusters", "bottlenecks", "betweenness", "accordance", "time"):
        assert word in stdout
    assert "bottleneck boundaries" in stdout
    pairs = [line for line in stdout.splitlines() if re.match(r"  \d+-\d+: .+ \| .+", line)]
    assert len(pairs) == summary["counts"]["bottleneck_pairs"]
    assert err == ""
