"""Streams as transition files: standard input ("-"), FIFOs and /dev/stdin, each read once."""
import gzip
import io
import os
import subprocess
import sys
import tempfile
import threading

import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.errors import ParameterError, TransitionFileError
from ogahc_nx.io import read_transitions

from io_files import HEADER, triple_counts, write_npz, write_parquet

pytest.importorskip("pyarrow")

ROWS = [(0, 0, 1), (1, 0, 2), (2, 1, 0)]
CSV = ("state,action,next_state\n" + "".join(f"{s},{a},{t}\n" for s, a, t in ROWS)).encode()


def stream_copies():
    return sorted(n for n in os.listdir(tempfile.gettempdir()) if n.startswith("ogahc-nx-stream-"))


class FakeStdin:
    def __init__(self, data):
        self.buffer = io.BytesIO(data)


def _bytes(tmp_path, fmt):
    if fmt == "csv":
        return CSV
    if fmt == "csv.gz":
        return gzip.compress(CSV)
    path = tmp_path / f"t.{fmt}"
    {"npz": write_npz, "parquet": write_parquet}[fmt](path, HEADER, ROWS)
    return path.read_bytes()


@pytest.mark.parametrize("fmt", ["csv", "csv.gz", "npz", "parquet"])
def test_standard_input_with_format(tmp_path, monkeypatch, fmt):
    monkeypatch.setattr(sys, "stdin", FakeStdin(_bytes(tmp_path, fmt)))
    before = stream_copies()
    G = read_transitions("-", format=fmt.split(".")[0])
    assert triple_counts(G) == {r: 1 for r in ROWS}
    assert stream_copies() == before


def test_standard_input_needs_a_format_and_names_itself_in_errors(monkeypatch):
    monkeypatch.setattr(sys, "stdin", FakeStdin(CSV + b"3,0,\n"))
    with pytest.raises(ParameterError, match="standard input .* pass format="):
        read_transitions("-")
    before = stream_copies()
    with pytest.raises(TransitionFileError, match=r"^<stdin>, line 5, column 'next_state'"):
        read_transitions("-", format="csv")
    assert stream_copies() == before


@pytest.mark.parametrize("name", ["log.csv", "log.csv.gz", "log.npz"])
def test_a_fifo_is_read_once(tmp_path, name):
    # The CSV reader opened the file twice: the second open waited for a writer forever.
    fifo = tmp_path / name
    os.mkfifo(fifo)
    data = _bytes(tmp_path, name.split(".", 1)[1])

    def write():
        with open(fifo, "wb") as f:
            f.write(data)

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    result = {}
    reader = threading.Thread(target=lambda: result.update(G=read_transitions(fifo)),
                              daemon=True)
    reader.start()
    reader.join(30)
    if reader.is_alive():  # release the reader waiting for a second writer, then fail
        with open(fifo, "wb"):
            pass
        reader.join(30)
        pytest.fail(f"reading the FIFO {name} hung")
    assert triple_counts(result["G"]) == {r: 1 for r in ROWS}


@pytest.mark.parametrize("path", ["-", "/dev/stdin"])
def test_cli_reads_a_pipe(tmp_path, path):
    root = os.path.dirname(os.path.dirname(os.path.abspath(ox.__file__)))
    env = dict(os.environ, PYTHONPATH=root)
    out = tmp_path / "o"
    run = subprocess.run([sys.executable, "-m", "ogahc_nx.cli", "analyse", path, "--format", "csv",
                          "--out", str(out), "--no-plot"], input=CSV, capture_output=True,
                         env=env, timeout=120)
    assert run.returncode == 0, run.stderr.decode()
    assert (out / "partition.csv").exists()
