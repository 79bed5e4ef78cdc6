"""ogahc_nx.experiments.checkpoint: task results kept as checked data, never as code."""
import json
import math
import pickle
import shutil
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from ogahc_nx import atomic, persistence
from ogahc_nx.cli import main as cli_main
from ogahc_nx.experiments import checkpoint, run_tasks, task_seeds
from ogahc_nx.experiments.checkpoint import (ResumeError, TaskStore, decode_result,
                                             encode_result, task_key)


def same(a, b, path="result"):
    """Equal with the same types everywhere, floats and arrays bit for bit."""
    assert type(a) is type(b), f"{path}: {type(a).__name__} came back as {type(b).__name__}"
    if isinstance(a, (np.ndarray, np.generic)):
        assert (a.dtype, np.shape(a)) == (b.dtype, np.shape(b)), path
        assert np.asarray(a).tobytes() == np.asarray(b).tobytes(), path
    elif isinstance(a, float):
        assert struct.pack("<d", a) == struct.pack("<d", b) or math.isnan(a) and math.isnan(b), path
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    elif isinstance(a, dict):
        assert len(a) == len(b), path
        for (k, x), (k2, y) in zip(a.items(), b.items()):
            same(k, k2, f"{path} key {k!r}")
            same(x, y, f"{path}[{k!r}]")
    else:
        assert a == b, path


def through_a_file(x):
    """``x`` encoded, written as JSON text, read back and decoded."""
    return decode_result(json.loads(json.dumps(encode_result(x), allow_nan=False)))


# -- the encoding is exact ---------------------------------------------------------------------
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(), st.integers(-2**70, 2**70), st.text(max_size=5),
    st.floats(allow_nan=True, allow_infinity=True),
)
dtypes = st.one_of(hnp.boolean_dtypes(), hnp.integer_dtypes(), hnp.unsigned_integer_dtypes(),
                   hnp.floating_dtypes(), hnp.complex_number_dtypes())
arrays = hnp.arrays(dtypes, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=3))
numpy_scalars = arrays.map(lambda a: a.reshape(-1)[0] if a.size else a.dtype.type(0))
hashable = st.one_of(scalars, st.tuples(st.integers(), st.text(max_size=3)))
values = st.recursive(
    st.one_of(scalars, arrays, numpy_scalars),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.tuples(inner, inner),
                            st.dictionaries(hashable, inner, max_size=4)),
    max_leaves=20,
)


@settings(max_examples=200, deadline=None)
@given(values)
def test_results_come_back_equal_with_their_types(x):
    same(x, through_a_file(x))


def test_byte_order_and_signed_zero_survive():
    x = [np.arange(3, dtype=">i4"), -0.0, np.float32(-0.0), np.array(np.nan, dtype="<f2"),
         {1: "int key", 1.5: "float key", (0, "a"): "tuple key", None: True}]
    same(x, through_a_file(x))


@pytest.mark.parametrize("value", [
    {1, 2}, frozenset({1}), object(), np.array([object()]), np.array(["a"]),
    np.zeros(2, dtype=[("a", "i4")]), np.datetime64("2020-01-01"), np.float128(1) if hasattr(np, "float128") else object(),
    type("Sub", (int,), {})(3), bytearray(b"x"),
])
def test_anything_but_data_is_refused_when_kept(value, tmp_path):
    with pytest.raises(TypeError, match="cannot keep"):
        encode_result({"rows": [value]})
    store = TaskStore(tmp_path, {"sweep": 1})
    with pytest.raises(TypeError, match="cannot keep"):
        store.put(task_key(abs, 1), value)
    assert len(store) == 0 and not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("bad, problem", [
    ({"pickle": "gASV"}, "not a checkpoint value"),
    ({"ndarray": ["|O", [1], "AAAAAAAAAAA="]}, "is not a number"),
    ({"ndarray": ["<f8", [2], "AAAAAAAAAAA="]}, "wrong length"),
    ({"ndarray": ["<f8", [-1], ""]}, "array shape"),
    ({"scalar": ["<M8[D]", "AAAAAAAAAAA="]}, "is not a number"),
    ({"float": "1e999"}, "not a checkpoint value"),
    ({"dict": [[[1], 2]]}, "a dict key"),
    ({"tuple": [1], "dict": []}, "not a checkpoint value"),
    ("deep", "nested too deeply"),
])
def test_decoding_builds_data_or_refuses(bad, problem):
    if bad == "deep":
        for _ in range(100000):
            bad = {"tuple": [bad]}
    with pytest.raises(ValueError, match=problem):
        decode_result(bad)


# -- what the experiments' tasks return ----------------------------------------------------------
def test_the_multitask_tasks_results_round_trip_exactly():
    from ogahc_nx.experiments.figure4 import multitask_task

    seq = task_seeds(0, 1)[0]
    for strategy, value, extra in [("ogahc", 0, {}), ("lgp", 10, {"terminal_skills": True}),
                                   ("offline", 5000, {}), ("predefined", None, {}), ("none", None, {})]:
        result = multitask_task({"strategy": strategy, "value": value, "run": 0, "seq": seq,
                                 "episodes": 2, "slip": 0.0, "params": extra})
        same(result, through_a_file(result))


@pytest.fixture
def kept_results(monkeypatch):
    """Every result a TaskStore keeps, as the task returned it."""
    kept = []
    put = TaskStore.put

    def keep(self, key, result):
        kept.append(result)
        put(self, key, result)

    monkeypatch.setattr(TaskStore, "put", keep)
    return kept


def _outputs(d):
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file()}


def _without_timing(raw):
    doc = json.loads(raw)
    doc.pop("timing", None), doc.pop("outputs", None)
    return doc


@pytest.mark.parametrize("argv", [
    ["linkage", "--quick", "--n-mdps", "1"],
    ["online", "--quick", "--n-mdps", "1"],
    ["multitask", "--runs", "1", "--episodes", "2", "--rho", "0", "--t-o", "10", "--m", "500"],
    ["skill-kinds", "--runs", "1", "--episodes", "2", "--slips", "0"],
], ids=lambda argv: argv[0])
def test_a_resumed_sweep_writes_the_bytes_of_an_uninterrupted_one(argv, tmp_path, kept_results):
    fresh, resumed = tmp_path / "fresh", tmp_path / "resumed"
    assert cli_main(["experiment", *argv, "--workers", "1", "--no-progress", "--out", str(fresh)]) == 0
    assert kept_results
    for result in kept_results:  # every kept result comes back exactly
        same(result, through_a_file(result))
    shutil.copytree(fresh / ".tasks", resumed / ".tasks")
    n_kept = len(kept_results)
    assert cli_main(["experiment", *argv, "--workers", "1", "--no-progress", "--resume",
                     "--out", str(resumed)]) == 0
    assert len(kept_results) == n_kept  # nothing was recomputed
    a, b = _outputs(fresh), _outputs(resumed)
    assert sorted(a) == sorted(b)
    for name in a:
        if name.endswith(".json"):
            assert _without_timing(a[name]) == _without_timing(b[name]), name
        else:
            assert a[name] == b[name], name


# -- nothing in the folder is run ----------------------------------------------------------------
class _Plant:
    """A pickle that, when loaded, creates the file ``marker``."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _planted_pickle(marker):
    return pickle.dumps(_Plant(marker))


def test_a_planted_pickle_is_never_loaded(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["experiment", "online", "--quick", "--n-mdps", "1", "--workers", "1", "--no-progress",
            "--out", str(out)]
    assert cli_main(argv) == 0
    store = out / ".tasks" / "online"
    keys = {p.stem for p in store.iterdir() if p.stem != "sweep"}
    assert len(keys) == 1
    marker = tmp_path / "PWNED"
    for key in keys:  # a pickle under the name of a task's checkpoint (of any version)
        (store / f"{key}.pkl").write_bytes(_planted_pickle(marker))
    assert cli_main(argv + ["--resume"]) == 0
    assert not marker.exists()
    # a pickle as the task's checkpoint itself is refused, in one line
    (key,) = keys
    (store / f"{key}.json").write_bytes(_planted_pickle(marker))
    assert cli_main(argv + ["--resume"]) == 2
    err = capsys.readouterr().err
    assert "damaged task result" in err and f"{key}.json" in err and err.count("\n") == 1
    assert not marker.exists()
    # and so is a pickle as the store's sweep.json
    (store / "sweep.json").write_bytes(_planted_pickle(marker))
    assert cli_main(argv + ["--resume"]) == 2
    assert "cannot resume" in capsys.readouterr().err
    assert not marker.exists()


def test_a_store_of_an_earlier_version_is_refused_unread(tmp_path, monkeypatch):
    marker = tmp_path / "PWNED"
    (tmp_path / "sweep.json").write_text(json.dumps(
        {"format": "ogahc_nx.TaskStore/1", "identity": {"sweep": 1}}))
    (tmp_path / f"{task_key(abs, -1)}.pkl").write_bytes(_planted_pickle(marker))
    monkeypatch.setattr(pickle, "load", None)  # nothing may unpickle
    monkeypatch.setattr(pickle, "loads", None)
    with pytest.raises(ResumeError, match="earlier version of ogahc_nx.*never loaded.*without --resume"):
        TaskStore(tmp_path, {"sweep": 1}, resume=True)
    # without --resume the old pickles are removed, unread
    assert run_tasks(abs, [-1], workers=1, progress=False, store=TaskStore(tmp_path, {"sweep": 1})) == [1]
    assert not marker.exists() and not list(tmp_path.glob("*.pkl"))


def _rewrite(path, edit):
    doc = json.loads(path.read_text())
    edit(doc["payload"])
    doc["sha256"] = atomic._digest(doc["payload"])
    path.write_text(json.dumps(doc))


@pytest.mark.parametrize("edit, problem", [
    (None, "checksum mismatch"),
    (lambda p: p.__setitem__("result", {"ndarray": ["|O", [1], "AAAAAAAAAAA="]}), "is not a number"),
    (lambda p: p.__setitem__("result", {"__reduce__": ["os.system", "touch PWNED"]}),
     "not a checkpoint value"),
    (lambda p: p.__setitem__("key", task_key(abs, -1)), "result of another task"),
    (lambda p: p.pop("key"), "not a task result"),
])
def test_an_edited_task_result_is_refused(tmp_path, edit, problem):
    store = TaskStore(tmp_path, {"sweep": 1})
    run_tasks(abs, [-1, -2], workers=1, progress=False, store=store)
    path = tmp_path / f"{task_key(abs, -2)}.json"
    if edit is None:
        path.write_text(path.read_text().replace('"result": 2', '"result": 3'))
    else:
        _rewrite(path, edit)
    with pytest.raises(ResumeError, match=problem):
        run_tasks(abs, [-1, -2], workers=1, progress=False,
                  store=TaskStore(tmp_path, {"sweep": 1}, resume=True))


def test_the_files_are_checked_json_with_a_version(tmp_path):
    store = TaskStore(tmp_path, {"sweep": 1})
    store.put(task_key(abs, 1), {"x": np.arange(2)})
    for path in tmp_path.iterdir():
        doc = json.loads(path.read_text())
        assert set(doc) == {"format", "sha256", "payload"}
        assert doc["format"] in (checkpoint._FORMAT, checkpoint._RESULT_FORMAT)
        assert doc["format"].endswith(("/1", "/2"))
