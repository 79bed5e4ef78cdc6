"""The console report stays short for any input, and raw observations get a warning."""
import numpy as np

from cli_helpers import run_cli


def write_log(path, rows, n_components):
    names = [f"o{i}" for i in range(n_components)]
    header = names + ["action"] + [f"next_{n}" for n in names]
    lines = [",".join(header)] + [",".join(map(str, row)) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return names


def test_many_components_warn_and_the_report_stays_short(tmp_path, capsys):
    rng = np.random.default_rng(0)
    # a random walk over 30 one-hot-like 20-component observations
    s, rows = 0, []
    for _ in range(400):
        t = int(rng.integers(30))
        rows.append([int(i == s) for i in range(20)] + [0] + [int(i == t) for i in range(20)])
        s = t
    names = write_log(tmp_path / "log.csv", rows, 20)
    code, out, err = run_cli(["analyse", str(tmp_path / "log.csv"), "--state", *names,
                              "--next-state", *[f"next_{n}" for n in names], "--psi", "-inf",
                              "--no-plot", "--betweenness-k", "0", "--out", str(tmp_path / "o")],
                             capsys)
    assert code == 0, err
    assert "the states have 20 components" in err and "--state-dims" in err
    assert len(out) < 8_000  # 30 singletons of 20 components: a few KB
    assert "more clusters (partition.csv lists every state)" not in out  # 30 fit


def test_hundreds_of_clusters_are_listed_in_part(tmp_path, capsys):
    # a path of 300 states, every state alone (psi -inf): the listing stops at 30
    rows = [[i, 0, i + 1] for i in range(300)]
    (tmp_path / "log.csv").write_text("state,action,next_state\n"
                                      + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    code, out, err = run_cli(["analyse", str(tmp_path / "log.csv"), "--psi", "-inf", "--no-plot",
                              "--betweenness-k", "0", "--out", str(tmp_path / "o")], capsys)
    assert code == 0, err
    assert "... 271 more clusters (partition.csv lists every state)" in out
    assert len(out) < 6_000
    assert "nearly every observation is new" in err  # 301 states for 300 transitions
