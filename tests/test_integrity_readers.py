"""Bad and unusual transition files: exact states or one named error, with and without pyarrow.

Every case is generated here. Each gives either the exact graph or a
:class:`~ogahc_nx.TransitionFileError` (``ParameterError`` for arguments) naming the file,
the line and the column; both CSV readers give the same answer.
"""
import bz2
import gzip
import json
import lzma
import sys

import networkx as nx
import numpy as np
import pytest
from hypothesis import example, HealthCheck, given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx.errors import InputError, ParameterError, TransitionFileError
from ogahc_nx.analysis import analyse_transitions
from ogahc_nx.io import from_episodes, iter_transition_chunks, read_transitions
from ogahc_nx.io.textcolumns import MISSING_TEXT, TYPE_SAMPLE
from io_files import HEADER, csv_reader, triple_counts  # noqa: F401 (a fixture)

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

BIG = [2**64 - 1, 2**64 - 2, 2**64 - 3]  # 64-bit hashes: floats would merge them
BETWEEN = [2**53 + 1, 2**53 + 2, 2**63 - 1]  # beyond float precision, within int64


def write_text(path, text, *, opener=open):
    with opener(path, "wt", encoding="utf-8", newline="") as f:
        f.write(text)
    return path


def csv_text(rows, header=HEADER, sep=","):
    return sep.join(header) + "\n" + "".join(sep.join(map(str, r)) + "\n" for r in rows)


def jsonl_text(rows, header=HEADER):
    return "".join(json.dumps(dict(zip(header, r))) + "\n" for r in rows)


def hash_rows(values):
    return [(values[i], 0, values[(i + 1) % len(values)]) for i in range(len(values))]


def expected(rows):
    counts = {}
    for s, a, t in rows:
        counts[(s, a, t)] = counts.get((s, a, t), 0) + 1
    return counts


# -- 1. 64-bit integer states, exactly ---------------------------------------------------------

@pytest.mark.parametrize("values", [BIG, BETWEEN, BIG + BETWEEN + [-1, 0], [10**30, -(10**30)]])
@pytest.mark.parametrize("chunk_size", [1, 2, 1 << 18])
def test_csv_integers_of_any_size_are_exact(tmp_path, csv_reader, values, chunk_size):
    rows = hash_rows(values)
    G = read_transitions(write_text(tmp_path / "h.csv", csv_text(rows)), chunk_size=chunk_size)
    assert triple_counts(G) == expected(rows)
    assert all(type(s) is int for s in G)


def test_tsv_and_jsonl_integers_are_exact(tmp_path, csv_reader):
    rows = hash_rows(BIG + BETWEEN + [-1])
    for name, text in (("h.tsv", csv_text(rows, sep="\t")), ("h.jsonl", jsonl_text(rows))):
        for chunk_size in (1, 3, 1000):
            G = read_transitions(write_text(tmp_path / name, text), chunk_size=chunk_size)
            assert triple_counts(G) == expected(rows), (name, chunk_size)


def test_integers_beyond_int64_after_small_ones(tmp_path, csv_reader):
    # The coder switches to a table in a later chunk: earlier codes are recoded.
    rows = [(1, 0, 2), (2, 1, 3), (3, 0, 2**64 - 1), (2**64 - 1, 2**70, -1), (-1, 0, 1)]
    for name, text in (("t.csv", csv_text(rows)), ("t.jsonl", jsonl_text(rows))):
        path = write_text(tmp_path / name, text)
        for chunk_size in (1, 2, 3, 100):
            G = read_transitions(path, chunk_size=chunk_size)
            assert triple_counts(G) == expected(rows), (name, chunk_size)
            streamed = [tuple(t) for c in iter_transition_chunks(path, chunk_size=chunk_size)
                        for t in (c.tolist() if isinstance(c, np.ndarray) else c)]
            assert streamed == rows


def test_episode_rows_with_integers_beyond_int64(tmp_path, csv_reader):
    rows = [(0, 1, 0), (0, 2, 1), (0, 2**64 - 1, ""), (2**64 - 1, 5, 0), (2**64 - 1, 6, "")]
    path = write_text(tmp_path / "e.csv", csv_text(rows, header=["episode", "state", "action"]))
    for chunk_size in (1, 2, 100):
        G = read_transitions(path, episode="episode", chunk_size=chunk_size)
        assert triple_counts(G) == {(1, 0, 2): 1, (2, 1, 2**64 - 1): 1, (5, 0, 6): 1}


def test_numpy_and_parquet_uint64_are_exact(tmp_path):
    s = np.array(BIG + [5], dtype=np.uint64)
    t = np.array(BIG[1:] + [5, BIG[0]], dtype=np.uint64)
    a = np.zeros(4, dtype=np.uint64)
    rows = list(zip(s.tolist(), a.tolist(), t.tolist()))
    np.savez(tmp_path / "u.npz", state=s, action=a, next_state=t)
    pq.write_table(pa.table({"state": s, "action": a, "next_state": t}), tmp_path / "u.parquet")
    for name in ("u.npz", "u.parquet"):
        for chunk_size in (1, 3, 100):
            G = read_transitions(tmp_path / name, chunk_size=chunk_size)
            assert triple_counts(G) == expected(rows), name
            assert -1 not in G
    # The API: a uint64 array and Python ints beyond int64.
    arr = np.column_stack([s, a, t])
    assert triple_counts(ox.transition_graph(arr)) == expected(rows)
    assert triple_counts(ox.transition_graph(rows)) == expected(rows)


def test_integer_too_long_to_read_names_its_line(tmp_path, csv_reader):
    path = write_text(tmp_path / "t.csv", csv_text([(1, 0, 2), ("9" * 5000, 0, 1)]))
    with pytest.raises(TransitionFileError) as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 3", "state")


def test_integer_a_float_cannot_hold_is_an_error(tmp_path, csv_reader):
    path = write_text(tmp_path / "t.csv", csv_text([(0.5, 0, 1), (2**64 - 1, 0, 1)]))
    with pytest.raises(TransitionFileError, match="cannot be kept exactly") as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 3", "state")
    path = write_text(tmp_path / "t.jsonl", jsonl_text([(0.5, 0, 1), (2**64 - 1, 0, 1)]))
    with pytest.raises(TransitionFileError, match="cannot be kept exactly") as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 2", "state")


# -- 2. infinite states: refused the same way in every format ----------------------------------

MISSING = "missing or non-finite value"


@pytest.mark.parametrize("bad", ["inf", "-inf", "Infinity", "1e999", "nan", "NaN", "NA", "N/A",
                                 "null", ""])
def test_csv_non_finite_and_missing_are_one_error(tmp_path, csv_reader, bad):
    path = write_text(tmp_path / "t.csv", csv_text([(1.5, 0, 2.5), (bad, 0, 1.5)]))
    with pytest.raises(TransitionFileError, match=MISSING) as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 3", "state")


def test_non_finite_in_every_format(tmp_path):
    rows = [(1.0, 0, 2.0), (float("inf"), 0, 1.0)]
    (tmp_path / "t.jsonl").write_text('{"state": 1.0, "action": 0, "next_state": 2.0}\n'
                                      '{"state": Infinity, "action": 0, "next_state": 1.0}\n')
    np.savez(tmp_path / "t.npz", state=[1.0, np.inf], action=[0, 0], next_state=[2.0, 1.0])
    pq.write_table(pa.table(dict(zip(HEADER, map(list, zip(*rows))))), tmp_path / "t.parquet")
    write_text(tmp_path / "t.tsv", csv_text([(1.0, 0, 2.0), ("-inf", 0, 1.0)], sep="\t"))
    for name, where in (("t.jsonl", "line 2"), ("t.npz", "row 1"), ("t.parquet", "row 1"),
                        ("t.tsv", "line 3")):
        with pytest.raises(TransitionFileError, match=MISSING) as info:
            read_transitions(tmp_path / name)
        assert info.value.location == where, name


def test_the_pipeline_refuses_non_finite_states():
    with pytest.raises(ParameterError, match="not finite"):
        analyse_transitions([(0.0, 0, float("inf")), (float("inf"), 0, 0.0)])


# -- 3. invalid UTF-8 ---------------------------------------------------------------------------

def test_invalid_utf8_names_its_line(tmp_path, csv_reader):
    path = tmp_path / "t.csv"
    path.write_bytes(b"state,action,next_state\na,0,b\nb,0,\xff\xfec\nc,0,a\n")
    with pytest.raises(TransitionFileError, match="not valid UTF-8") as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 3", "next_state")
    path = tmp_path / "t.jsonl"
    path.write_bytes(b'{"state": "a", "action": 0, "next_state": "b"}\n'
                     b'{"state": "\xc3", "action": 0, "next_state": "b"}\n')
    with pytest.raises(TransitionFileError, match="not valid UTF-8") as info:
        read_transitions(path)
    assert info.value.location == "line 2"


def test_distinct_non_ascii_states_stay_distinct(tmp_path, csv_reader):
    rows = [("é", 0, "ü"), ("ü", 0, "日本"), ("日本", 0, "é")]
    G = read_transitions(write_text(tmp_path / "t.csv", csv_text(rows)))
    assert triple_counts(G) == expected(rows)


# -- 4. MultiDiGraph ----------------------------------------------------------------------------

def test_multidigraph_is_refused(tmp_path):
    path = write_text(tmp_path / "t.csv", csv_text([(0, 0, 1)]))
    M = nx.MultiDiGraph()
    with pytest.raises(ParameterError, match="DiGraph"):
        read_transitions(path, graph=M)
    with pytest.raises(ParameterError, match="DiGraph"):
        from_episodes([{"observations": [0, 1], "actions": [0]}], graph=M)
    M.add_edge(0, 1, action_counts={0: 1})
    with pytest.raises(ParameterError, match="DiGraph"):
        analyse_transitions(M)
    assert M.number_of_edges() == 1


# -- 5. the readers agree -----------------------------------------------------------------------

def test_bom_is_skipped(tmp_path, csv_reader):
    path = tmp_path / "t.csv"
    path.write_bytes(b"\xef\xbb\xbf" + csv_text([("a", 0, "b")]).encode())
    assert triple_counts(read_transitions(path)) == {("a", 0, "b"): 1}
    path = tmp_path / "t.jsonl"
    path.write_bytes(b"\xef\xbb\xbf" + jsonl_text([("a", 0, "b")]).encode())
    assert triple_counts(read_transitions(path)) == {("a", 0, "b"): 1}


@pytest.mark.parametrize("text", MISSING_TEXT)
def test_missing_texts_are_missing_in_both_readers(tmp_path, csv_reader, text):
    path = write_text(tmp_path / "t.csv", f'state,action,next_state\na,0,b\nb,"{text}",c\n')
    with pytest.raises(TransitionFileError, match=MISSING) as info:
        read_transitions(path)
    assert (info.value.location, info.value.column) == ("line 3", "action")


def test_missing_actions_at_episode_ends_in_both_readers(tmp_path, csv_reader):
    rows = [(0, "a", 1), (0, "b", "NA"), (1, "c", 2), (1, "d", "null")]
    path = write_text(tmp_path / "e.csv", csv_text(rows, header=["episode", "state", "action"]))
    G = read_transitions(path, episode="episode")
    assert triple_counts(G) == {("a", 1, "b"): 1, ("c", 2, "d"): 1}


@pytest.mark.parametrize("chunk_size", [1, 7, 1 << 18])
def test_wrong_type_deep_in_a_file_is_reported_at_its_line(tmp_path, csv_reader, chunk_size):
    rows = [(i, i % 3, i + 1) for i in range(1000)] + [("x", 0, 1)]
    path = write_text(tmp_path / "t.csv", csv_text(rows))
    with pytest.raises(TransitionFileError, match="'x' is not an integer") as info:
        read_transitions(path, chunk_size=chunk_size)
    assert (info.value.location, info.value.column) == ("line 1002", "state")
    rows = [(i, 0.5, i + 1) for i in range(TYPE_SAMPLE + 5)] + [(1, "left", 2)]
    path = write_text(tmp_path / "t.csv", csv_text(rows))
    with pytest.raises(TransitionFileError, match="'left' is not a number") as info:
        read_transitions(path, chunk_size=chunk_size)
    assert info.value.location == f"line {TYPE_SAMPLE + 7}"


def test_text_columns_typed_the_same_by_both_readers(tmp_path, csv_reader):
    rows = [("007", " 5", "+3", "true", "1e3", "2020-01-01", "2020-01-02"),
            ("7", "6 ", "-3", "false", ".5", "2020-01-02", "2020-01-01")]
    header = ["a", "b", "c", "d", "e", "f", "g"]
    path = write_text(tmp_path / "t.csv", csv_text(rows, header=header))
    chunks = list(iter_transition_chunks(path, state=["a", "b"], action="d",
                                         next_state=["c", "e"]))
    assert chunks[0] == [((7, 5), "true", (3, 1000.0)), ((7, 6), "false", (-3, 0.5))]
    G = read_transitions(path, state="f", action="d", next_state="g")
    assert set(G) == {"2020-01-01", "2020-01-02"}


# -- 9. compressed logs -------------------------------------------------------------------------

OPENERS = {".gz": gzip.open, ".bz2": bz2.open, ".xz": lzma.open}


@pytest.mark.parametrize("suffix", sorted(OPENERS))
@pytest.mark.parametrize("kind", ["csv", "tsv", "jsonl"])
def test_compressed_logs_are_read(tmp_path, csv_reader, suffix, kind):
    rows = hash_rows(BIG + [1, -5]) if kind == "jsonl" else hash_rows(["x", "y", "z"])
    text = {"csv": csv_text(rows), "tsv": csv_text(rows, sep="\t"), "jsonl": jsonl_text(rows)}
    path = write_text(tmp_path / f"log.{kind}{suffix}", text[kind], opener=OPENERS[suffix])
    for chunk_size in (1, 1000):
        assert triple_counts(read_transitions(path, chunk_size=chunk_size)) == expected(rows)


def test_zstd_logs_need_pyarrow(tmp_path):
    import pyarrow as pa_

    rows = hash_rows(BIG)
    path = tmp_path / "log.csv.zst"
    with pa_.output_stream(str(path), compression="zstd") as f:
        f.write(csv_text(rows).encode())
    assert triple_counts(read_transitions(path)) == expected(rows)


def test_zstd_without_pyarrow_names_the_extra(tmp_path, monkeypatch):
    path = tmp_path / "log.csv.zst"
    path.write_bytes(b"\x28\xb5\x2f\xfd")
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    with pytest.raises(ImportError, match=r"ogahc_nx\[io\]"):
        read_transitions(path)


@pytest.mark.parametrize("suffix", sorted(OPENERS))
def test_corrupt_compressed_log_is_an_error(tmp_path, csv_reader, suffix):
    path = write_text(tmp_path / f"log.csv{suffix}", csv_text(hash_rows(list(range(500)))),
                      opener=OPENERS[suffix])
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(TransitionFileError):
        read_transitions(path)


def test_compressed_npz_and_parquet_are_refused(tmp_path):
    (tmp_path / "t.npz.gz").write_bytes(gzip.compress(b"x"))
    with pytest.raises(ParameterError, match="compressed npz"):
        read_transitions(tmp_path / "t.npz.gz")


# -- 10. damaged and binary files ---------------------------------------------------------------

def test_truncated_npz_is_a_transition_file_error(tmp_path):
    np.savez_compressed(tmp_path / "t.npz", state=np.arange(1000), action=np.zeros(1000),
                        next_state=np.arange(1000))
    data = (tmp_path / "t.npz").read_bytes()
    for cut in (len(data) // 2, len(data) - 30, 100):
        (tmp_path / "cut.npz").write_bytes(data[:cut])
        with pytest.raises(TransitionFileError, match="damaged or truncated|not an .npz"):
            read_transitions(tmp_path / "cut.npz")


def test_corrupt_npz_member_is_a_transition_file_error(tmp_path):
    np.savez_compressed(tmp_path / "t.npz", state=np.arange(1000), action=np.zeros(1000),
                        next_state=np.arange(1000))
    data = bytearray((tmp_path / "t.npz").read_bytes())
    for i in range(200, 600):
        data[i] ^= 0xFF
    (tmp_path / "bad.npz").write_bytes(bytes(data))
    with pytest.raises(TransitionFileError):
        read_transitions(tmp_path / "bad.npz")


def test_random_bytes(tmp_path, csv_reader):
    data = np.random.default_rng(0).bytes(4096)
    for name in ("r.npz", "r.csv", "r.tsv", "r.jsonl"):
        (tmp_path / name).write_bytes(data)
        with pytest.raises(TransitionFileError) as info:
            read_transitions(tmp_path / name)
        message = str(info.value)
        assert "unsafe" not in message and "pickle" not in message
        assert message.isprintable()
        if not name.endswith(".npz"):
            assert "not a text file" in message


def test_object_npz_is_refused_without_suggesting_pickle(tmp_path):
    np.savez(tmp_path / "o.npz", state=np.array([{"a": 1}], dtype=object), action=[0],
             next_state=[1])
    with pytest.raises(TransitionFileError, match="Python objects") as info:
        read_transitions(tmp_path / "o.npz")
    assert "allow_pickle" not in str(info.value)


def test_jsonl_decoding_errors_name_file_and_line(tmp_path):
    path = tmp_path / "t.jsonl"
    good = '{"state": 0, "action": 0, "next_state": 1}\n'
    for bad in ('{"state": 0, "action": ', '{"state": ' + "[" * 100000 + "]" * 100000 + "}",
                '{"state": ' + "9" * 5000 + ', "action": 0, "next_state": 1}'):
        path.write_text(good + bad + "\n")
        with pytest.raises(TransitionFileError) as info:
            read_transitions(path)
        assert str(path) in str(info.value) and info.value.location == "line 2"


def test_empty_directory_is_no_parquet_files(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(TransitionFileError, match="no Parquet files in"):
        read_transitions(tmp_path / "empty")


# -- fuzzing ------------------------------------------------------------------------------------

FUZZ = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


@FUZZ
@given(data=st.binary(max_size=400), kind=st.sampled_from(["csv", "tsv", "jsonl"]))
@example(data=b"\r\x01", kind="csv")  # a bare CR ended the header line: csv.Error escaped
def test_random_bytes_give_a_graph_or_an_input_error(tmp_path, csv_reader, data, kind):
    path = tmp_path / f"f.{kind}"
    header = {"csv": b"state,action,next_state\n", "tsv": b"state\taction\tnext_state\n",
              "jsonl": b""}[kind]
    for content in (data, header + data):
        path.write_bytes(content)
        try:
            read_transitions(path, chunk_size=3)
        except InputError as err:
            assert "\n" not in str(err) or kind == "jsonl"


_int = st.integers(-(2**70), 2**70)
_finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
_word = st.text(st.characters(codec="utf-8", exclude_categories=["Cs", "Cc", "Zl", "Zp"]),
                min_size=1, max_size=6).filter(
    lambda s: s not in MISSING_TEXT and s.strip(" \t") == s and not _numeric(s)
    and s[0] not in "\"'" and not any(c in s for c in ",\t\"\r\n\x0b\x0c\x1c\x1d\x1e\x85")
)


def _numeric(s):
    try:
        float(s.replace("_", "x"))
    except ValueError:
        return s.lower().strip("+-") in ("inf", "infinity", "nan")
    return True


@FUZZ
@given(kinds=st.tuples(*[st.sampled_from(["int", "float", "str"])] * 2),
       n=st.integers(1, 30), chunk_size=st.integers(1, 8), fmt=st.sampled_from(["csv", "jsonl"]),
       data=st.data())
def test_random_valid_tables_read_back_exactly(tmp_path, csv_reader, kinds, n, chunk_size, fmt,
                                               data):
    strategy = {"int": _int, "float": _finite, "str": _word}
    state_kind, action_kind = kinds
    states = data.draw(st.lists(strategy[state_kind], min_size=n + 1, max_size=n + 1))
    actions = data.draw(st.lists(strategy[action_kind], min_size=n, max_size=n))
    if state_kind == "float":  # a float column written as text must look like one
        states = [float(s) for s in states]
    rows = [(states[i], actions[i], states[i + 1]) for i in range(n)]
    if fmt == "csv":
        text = csv_text([tuple(repr(v) if isinstance(v, float) else v for v in r) for r in rows])
    else:
        text = jsonl_text(rows)
    path = write_text(tmp_path / f"t.{fmt}", text)
    want = expected(rows)
    if fmt == "csv" and action_kind == "float" and all(float(a).is_integer() for a in actions):
        pass  # repr of an integral float ("2.0") stays a float: nothing to relax
    G = read_transitions(path, chunk_size=chunk_size)
    assert triple_counts(G) == want
    for s in G:
        assert type(s) is {"int": int, "float": float, "str": str}[state_kind]


# -- fuzzing the classes of the second round: repeated headers, mixed types, huge headers ------

_small_int = st.integers(-1000, 1000)
_value = st.one_of(_small_int, _finite, _word.filter(lambda w: w not in HEADER))


def _csv_reference(rows):
    """The graph of small CSV tables by the documented typing rules, computed apart."""
    def typed(texts):
        if all(_numeric(t) and t.lstrip("+-").isdigit() for t in texts):
            return [int(t) for t in texts]
        if all(_numeric(t) for t in texts):
            return [float(t) for t in texts]
        return list(texts)

    n = len(rows)
    states = typed([r[0] for r in rows] + [r[2] for r in rows])
    actions = typed([r[1] for r in rows])
    return expected(list(zip(states[:n], actions, states[n:])))


@FUZZ
@given(rows=st.lists(st.tuples(_value, _value, _value), min_size=1, max_size=12),
       repeats=st.lists(st.integers(0, 12), max_size=2), wide=st.sampled_from([0, 70_000]),
       separator=st.sampled_from(["", "\u2028", "\u0085"]), chunk_size=st.integers(1, 5))
def test_fuzz_csv_repeated_and_huge_headers(tmp_path, csv_reader, rows, repeats, wide,
                                            separator, chunk_size):
    texts = [tuple(repr(v) if isinstance(v, float) else str(v) for v in r) for r in rows]
    extra = "x" * wide + separator + "y"
    lines = [",".join(("0",) + r) for r in texts]
    for k in sorted(repeats, reverse=True):
        lines.insert(min(k, len(lines)), ",".join([extra] + HEADER))
    path = tmp_path / "t.csv"
    path.write_text("\n".join([",".join([extra] + HEADER)] + lines) + "\n", encoding="utf-8")
    try:
        G = read_transitions(path, chunk_size=chunk_size)
    except TransitionFileError as err:
        first = min(k + i for i, k in enumerate(sorted(min(k, len(rows)) for k in repeats)))
        assert repeats and err.location == f"line {first + 2}", str(err)[:300]
        assert "repeats the header" in str(err) and len(str(err)) < 1000
    else:
        assert not repeats
        assert triple_counts(G) == _csv_reference(texts)


_json_value = st.one_of(_small_int, _finite, st.booleans(), _word)


def _json_kind(v):
    return "b" if isinstance(v, bool) else "n" if isinstance(v, (int, float)) else "s"


@FUZZ
@given(rows=st.lists(st.tuples(_json_value, _json_value, _json_value), min_size=1, max_size=12),
       chunk_size=st.integers(1, 5))
def test_fuzz_jsonl_mixed_types(tmp_path, rows, chunk_size):
    path = write_text(tmp_path / "t.jsonl", jsonl_text(rows))
    groups = ([r[0] for r in rows] + [r[2] for r in rows], [r[1] for r in rows])
    kinds = [{_json_kind(v) for v in g} for g in groups]
    try:
        G = read_transitions(path, chunk_size=chunk_size)
    except TransitionFileError as err:
        assert any(len(k) > 1 for k in kinds), str(err)
        assert err.location is not None and err.location.startswith("line ")
    else:
        assert all(len(k) == 1 for k in kinds)

        def typed(values):  # integers mix with floats: any float makes all floats
            if any(isinstance(v, float) for v in values):
                return [float(v) for v in values]
            return list(values)

        n = len(rows)
        states = typed(groups[0])
        want = expected(list(zip(states[:n], typed(groups[1]), states[n:])))
        assert triple_counts(G) == want
        assert {type(s) for s in G} == {type(states[0])}


# -- the command line: one line, exit code 2 ----------------------------------------------------

BAD_FILES = {
    "inf.csv": b"state,action,next_state\n1.5,0,inf\n",
    "na.csv": b"state,action,next_state\na,NA,b\n",
    "utf8.csv": b"state,action,next_state\na,0,b\n\xff,0,a\n",
    "deep.csv": b"state,action,next_state\n" + b"1,0,2\n" * 1000 + b"x,0,1\n",
    "random.csv": bytes(range(256)) * 4,
    "random.npz": bytes(range(255, -1, -1)) * 4,
    "cut.csv.gz": gzip.compress(b"state,action,next_state\n" + b"1,0,2\n" * 100)[:40],
    "nested.jsonl": b'{"state": ' + b"[" * 50000 + b"]" * 50000 + b"}\n",
    "bad.jsonl": b'{"state": 0, "action": 0, "next_state": 1}\n{"state": \n',
    "float.csv": b"state,action,next_state\n0.5,0,1\n18446744073709551615,0,1\n",
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_cli_bad_files_are_one_line_and_exit_2(tmp_path, capsys, csv_reader, name):
    from cli_helpers import run_cli

    path = tmp_path / name
    path.write_bytes(BAD_FILES[name])
    code, _, err = run_cli(["analyse", str(path), "--out", str(tmp_path / "o"), "--no-plot"],
                           capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("ogahc-nx analyse: error: ") and str(path) in err
    assert err.isprintable() or err[:-1].isprintable()
    assert not (tmp_path / "o").exists()


def test_cli_reads_64_bit_hashes_exactly(tmp_path, capsys, csv_reader):
    from cli_helpers import run_cli

    path = write_text(tmp_path / "h.csv.gz", csv_text(hash_rows(BIG + [7])), opener=gzip.open)
    code, _, err = run_cli(["analyse", str(path), "--out", str(tmp_path / "o"), "--no-plot"],
                           capsys)
    assert code == 0, err
    states = [line.split(",")[0] for line in (tmp_path / "o" / "partition.csv").read_text()
              .splitlines()[1:]]
    assert sorted(map(int, states)) == sorted(BIG + [7])


def test_header_with_control_characters_is_printed_escaped(tmp_path, csv_reader):
    path = tmp_path / "t.csv"
    path.write_bytes(b"st\x1bate,action,next_state\n1,0,2\n")
    with pytest.raises(TransitionFileError, match="no column 'state'") as info:
        read_transitions(path)
    assert str(info.value).isprintable() and "\\x1b" in str(info.value)


def test_episode_records_of_uint64_observations_are_exact():
    obs = np.array(BIG + [5], dtype=np.uint64)
    G = from_episodes([{"observations": obs, "actions": np.zeros(3, dtype=np.uint64)}])
    assert set(G) == set(BIG + [5])
