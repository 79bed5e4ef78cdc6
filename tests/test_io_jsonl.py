"""Tests of ogahc_nx.io: JSON Lines files."""
import pytest

from ogahc_nx.io import (
    TransitionFileError,
    read_transitions,
)

from io_files import (
    write_jsonl,
    write_parquet,
    HEADER,
)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


@pytest.mark.parametrize(
    "line, column, problem",
    [
        ('{"state": [0, 1], "action": 1, "next_state": 2}', "state", "is a JSON list"),
        ('{"state": 1, "action": "up", "next_state": 2}', "action", "keep one type"),
        ('{"state": 1, "action": 1, "next_state": {"a": 1}}', "next_state", "is a JSON dict"),
    ],
)
def test_jsonl_wrong_type(tmp_path, line, column, problem):
    path = tmp_path / "t.jsonl"
    path.write_text('{"state": 0, "action": 1, "next_state": 1}\n' + line + "\n")
    with pytest.raises(TransitionFileError, match=problem) as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 2", column)


def test_jsonl_type_change_across_chunks(tmp_path):
    path = write_jsonl(tmp_path / "t.jsonl", HEADER, [(0, 1, 1), (1, 1, 2), ("a", 1, 2)])
    with pytest.raises(TransitionFileError, match="line 3, column 'state'.*one type"):
        read_transitions(path, chunk_size=2)


def test_jsonl_bad_json(tmp_path):
    path = tmp_path / "t.jsonl"
    path.write_text('{"state": 0, "action": 1, "next_state": 1}\n\n{"state": 0,\n')
    with pytest.raises(TransitionFileError, match=r"t\.jsonl, line 3: not valid JSON"):
        read_transitions(path)


def test_state_and_next_state_types_must_agree(tmp_path):
    path = write_parquet(tmp_path / "t.parquet", HEADER, [(0, 1, "a")])
    with pytest.raises(TransitionFileError, match="'next_state': holds strings but column 'state'"):
        read_transitions(path)
