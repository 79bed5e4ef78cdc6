"""``--ground-truth FILE`` and ``ox.read_partition``: scoring against a user's own partition."""
import json

import pytest

import ogahc_nx as ox
from ogahc_nx.errors import PartitionFileError

from cli_helpers import run_cli, two_rooms as shared_two_rooms, write_grid_log


def two_rooms(side=4):
    return shared_two_rooms(side)


def analyse(tmp_path, capsys, *extra):
    log = write_grid_log(tmp_path / "rooms.csv", two_rooms())
    out = tmp_path / "out"
    code, stdout, err = run_cli(["analyse", str(log), "--state", "x", "y", "--next-state",
                                 "next_x", "next_y", "--out", str(out), "--no-plot", *extra],
                                capsys)
    return code, stdout, err, out


def test_read_partition_reads_back_partition_csv(tmp_path, capsys):
    code, _, err, out = analyse(tmp_path, capsys)
    assert code == 0, err
    read = ox.read_partition(out / "partition.csv")
    rows = (out / "partition.csv").read_text().splitlines()[1:]
    expected = {}
    for row in rows:
        x, y, cluster = row.split(",")
        expected.setdefault(cluster, set()).add((int(x), int(y)))
    assert sorted(map(sorted, read)) == sorted(map(sorted, expected.values()))


def test_the_summary_scores_against_a_given_truth(tmp_path, capsys):
    side = 4
    # a truth that puts the door cell (2, 4) and the left room together, but the last
    # column of the left room in the right room: accordance and ARI below 1, by hand
    left = {(r, c) for r in range(side) for c in range(side - 1)} | {(side // 2, side)}
    right = two_rooms(side) - left
    truth = tmp_path / "truth.csv"
    truth.write_text("x,y,cluster\n" + "".join(f"{r},{c},{0 if (r, c) in left else 1}\n"
                                              for (r, c) in sorted(two_rooms(side))))
    code, stdout, err, out = analyse(tmp_path, capsys, "--ground-truth", str(truth))
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    partition = ox.read_partition(out / "partition.csv")
    truth_partition = [frozenset(left), frozenset(right)]
    g = summary["ground_truth"]
    assert g["accordance"] == pytest.approx(ox.accordance(partition, truth_partition))
    assert g["adjusted_rand_index"] == pytest.approx(ox.adjusted_rand_index(partition, truth_partition))
    # by hand: count the ordered pairs of states on which the two partitions agree
    found = {v: i for i, c in enumerate(partition) for v in c}
    true = {v: i for i, c in enumerate(truth_partition) for v in c}
    states = sorted(found)
    agree = sum((found[u] == found[v]) == (true[u] == true[v]) for u in states for v in states)
    assert g["accordance"] == pytest.approx(agree / len(states) ** 2)
    assert sorted(map(len, partition)) == [16, 17] and g["accordance"] < 1
    assert "truth        accordance" in stdout and "ARI" in stdout
    assert 0 < g["precision_boundary"] <= 1 and g["recall_betweenness"] is not None


def test_a_truth_whose_states_do_not_match_is_one_line(tmp_path, capsys):
    truth = tmp_path / "truth.csv"
    truth.write_text("state,cluster\n0,a\n1,b\n")
    code, _, err, out = analyse(tmp_path, capsys, "--ground-truth", str(truth))
    assert code == 2 and "--ground-truth" in err and "no cluster for 33" in err
    assert len(err.strip().splitlines()) == 1 and not (out / "summary.json").exists()


@pytest.mark.parametrize("text, message", [
    ("", "empty file"),
    ("x,y,label\n0,0,a\n", "no column 'cluster'"),
    ("cluster\na\n", "no state column"),
    ("x,y,cluster\n0,0,a\n0,,b\n", "line 3, column 'y': empty value"),
    ("x,y,cluster\n0,0,a\n0,0,b\n", "listed twice"),
    ("x,y,cluster\n0,0\n", "2 values, the header has 3"),
])
def test_bad_partition_files_name_the_problem(tmp_path, text, message):
    path = tmp_path / "p.csv"
    path.write_text(text)
    with pytest.raises(PartitionFileError, match=message):
        ox.read_partition(path)


def test_values_are_typed_per_column_and_tuples_come_back(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text('state,cluster\n1,a\n2.5,a\nx,b\n"(1, 2)",b\n')
    P = ox.read_partition(path)
    assert frozenset({"1", "2.5"}) in P and frozenset({"x", (1, 2)}) in P
    path.write_text("state,cluster\n1,a\n2.5,a\n")
    assert ox.read_partition(path) == [frozenset({1.0, 2.5})]
