"""Benchmark ``ogahc_nx.io.read_transitions`` on large CSV and Parquet files.

The script writes a random walk on a grid (``state, action, next_state`` integer columns)
to a CSV and a Parquet file in a temporary directory, then reads each file

* with ``read_transitions`` (the sample transition graph, streamed in chunks), and
* with a peer: ``pandas.read_csv`` / ``pandas.read_parquet`` of the whole file, and
  building the list of Python tuples ``(s, a, s')`` a naive loader would keep.

Each measurement runs in a fresh subprocess so that its peak resident memory (the
process's peak RSS less its RSS after the imports) is its own. Usage::

    python benchmarks/bench_io.py              # 10**7 rows
    python benchmarks/bench_io.py --rows 100000

Needs the ``io`` extra (pyarrow, pandas).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from _common import memory, reset_peak


def random_walk(rows, width, seed=0):
    """A random walk on a width x width grid, reflected at the border (numpy only)."""
    rng = np.random.default_rng(seed)
    actions = rng.integers(0, 4, rows, dtype=np.int64)
    dr = np.array([-1, 0, 1, 0], dtype=np.int64)[actions]
    dc = np.array([0, 1, 0, -1], dtype=np.int64)[actions]
    period = 2 * width

    def fold(steps):
        x = (np.concatenate([[width // 2], width // 2 + np.cumsum(steps)])) % period
        return np.where(x < width, x, period - 1 - x)

    states = fold(dr) * width + fold(dc)
    return states[:-1], actions, states[1:]


def write_files(folder, rows, width):
    import pyarrow as pa
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    s, a, t = random_walk(rows, width)
    table = pa.table({"state": s, "action": a, "next_state": t})
    csv_path = os.path.join(folder, "walk.csv")
    pq_path = os.path.join(folder, "walk.parquet")
    pacsv.write_csv(table, csv_path)
    pq.write_table(table, pq_path, row_group_size=1 << 20)
    distinct = len(np.unique((s * 4 + a) * width * width + t))
    return csv_path, pq_path, distinct


def measure(case, path):
    """Run one case in this process; return seconds and peak memory above baseline."""
    import networkx  # noqa: F401
    import pandas as pd
    import pyarrow.csv  # noqa: F401
    import pyarrow.parquet  # noqa: F401

    from ogahc_nx.io import read_transitions

    reset_peak()
    base, _ = memory()
    start = time.perf_counter()
    if case == "read_transitions":
        G = read_transitions(path)
        result = G.number_of_edges()
    elif case == "pandas":
        df = pd.read_csv(path) if path.endswith(".csv") else pd.read_parquet(path)
        result = len(df)
    elif case == "tuples":
        df = pd.read_csv(path) if path.endswith(".csv") else pd.read_parquet(path)
        tuples = list(zip(df["state"].tolist(), df["action"].tolist(),
                          df["next_state"].tolist()))
        del df
        result = len(tuples)
    else:
        raise ValueError(case)
    seconds = time.perf_counter() - start
    peak = memory()[1] - base
    return {"seconds": seconds, "peak_bytes": max(peak, 0), "result": result}


def run_case(case, path):
    out = subprocess.run(
        [sys.executable, __file__, "--case", case, "--file", path],
        check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=10**7, help="rows per file (default 1e7)")
    parser.add_argument("--width", type=int, default=100, help="grid width (default 100)")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--file", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(measure(args.case, args.file)))
        return

    with tempfile.TemporaryDirectory() as folder:
        t0 = time.perf_counter()
        csv_path, pq_path, distinct = write_files(folder, args.rows, args.width)
        print(
            f"{args.rows:,} rows, random walk on a {args.width}x{args.width} grid, "
            f"{distinct:,} distinct (s, a, s'); files written in {time.perf_counter() - t0:.1f} s "
            f"(CSV {os.path.getsize(csv_path) / 2**20:.0f} MiB, "
            f"Parquet {os.path.getsize(pq_path) / 2**20:.0f} MiB)"
        )
        print()
        header = f"| {'file':8} | {'reader':36} | {'seconds':>8} | {'rows/s':>12} | " \
                 f"{'peak MiB':>9} | {'time vs peer':>12} | {'memory vs peer':>14} |"
        print(header)
        print("|" + "|".join("-" * (len(c)) for c in header.split("|")[1:-1]) + "|")
        for label, path in (("CSV", csv_path), ("Parquet", pq_path)):
            ours = run_case("read_transitions", path)
            peers = {
                "pandas": run_case("pandas", path),
                "tuples": run_case("tuples", path),
            }
            assert ours["result"] <= distinct
            reader = "pandas.read_csv" if label == "CSV" else "pandas.read_parquet"
            names = {
                "read_transitions": "ogahc_nx.io.read_transitions",
                "pandas": f"{reader} (whole file)",
                "tuples": f"{reader} + list of tuples",
            }
            rows = [("read_transitions", ours)] + list(peers.items())
            for case, m in rows:
                ratio_t = m["seconds"] / ours["seconds"]
                ratio_m = m["peak_bytes"] / max(ours["peak_bytes"], 1)
                print(
                    f"| {label:8} | {names[case]:36} | {m['seconds']:8.2f} | "
                    f"{args.rows / m['seconds']:12,.0f} | {m['peak_bytes'] / 2**20:9.0f} | "
                    f"{ratio_t:11.2f}x | {ratio_m:13.2f}x |"
                )
        print()
        print("ratios: the reader's seconds and peak memory divided by read_transitions'.")


if __name__ == "__main__":
    main()
