"""Counting a partitioned Parquet log on a Dask cluster against the local streaming reader.

``read_transitions(DIR, scheduler="local")`` (a ``distributed.LocalCluster`` with one
single-threaded worker process per CPU: every file is read and counted on a worker, only
the distinct (s, a, s') with counts go back, the client sums them and builds the graph)
next to ``read_transitions(DIR)`` (the local reader, streaming the files in chunks of
2^18 rows), on the same data set, each in a fresh process:

* rows/s over the whole call (reading, counting and building the ``nx.DiGraph``);
* peak resident memory of the calling process (``VmHWM``; for Dask, the client — the
  workers are other processes, whose own peaks are reported beside it);
* that both give the same graph (nodes, edges and every count).

The data set: ``--rows`` transitions (default 10^8) in ``--files`` Parquet files of
int64 columns ``state, action, next_state``: uniformly random states of a square grid
of about ``--states`` cells and a random move (one of 4, reflected at the border).
It is written once into ``--folder`` (kept, and reused when it exists with the same
parameters) or a temporary folder.

    python benchmarks/bench_dask.py                       # 10^8 rows (about 2 GB on disk)
    python benchmarks/bench_dask.py --rows 10000000 --files 10   # a smaller run

Needs the ``io`` and ``distributed`` extras (pyarrow, distributed) and psutil.
"""
import argparse
import json
import os
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _common import fmt_mib, fmt_ratio, fmt_seconds, load_average, markdown_table, memory, run_case  # noqa: E402


def write_dataset(folder, rows, files, states, seed=0):
    """The Parquet data set (one file per part); returns (folder, seconds) and reuses a
    data set written before with the same parameters."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    stamp = os.path.join(folder, "_parameters.json")
    params = {"rows": rows, "files": files, "states": states, "seed": seed}
    if os.path.exists(stamp) and json.load(open(stamp)) == params:
        return folder, 0.0
    os.makedirs(folder, exist_ok=True)
    side = max(2, int(round(states ** 0.5)))
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    for f, part in enumerate(np.array_split(np.arange(rows), files)):
        n = len(part)
        x, y = rng.integers(0, side, n), rng.integers(0, side, n)
        a = rng.integers(0, 4, n)
        dx = np.choose(a, [1, -1, 0, 0])
        dy = np.choose(a, [0, 0, 1, -1])
        nx_, ny_ = np.clip(x + dx, 0, side - 1), np.clip(y + dy, 0, side - 1)
        table = pa.table({"state": x * side + y, "action": a, "next_state": nx_ * side + ny_})
        pq.write_table(table, os.path.join(folder, f"part-{f:04d}.parquet"))
        print(f"wrote file {f + 1}/{files}", file=sys.stderr, end="\r", flush=True)
    print(file=sys.stderr)
    with open(stamp, "w") as fh:
        json.dump(params, fh)
    return folder, time.perf_counter() - start


def case_read(folder, scheduler):
    import psutil

    import ogahc_nx as ox

    workers_peak = []
    start = time.perf_counter()
    if scheduler == "local":
        # watch the worker processes' resident memory while the cluster runs
        import threading

        me, peaks, done = psutil.Process(), {}, threading.Event()

        def watch():
            while not done.is_set():
                for child in me.children(recursive=True):
                    try:
                        peaks[child.pid] = max(peaks.get(child.pid, 0), child.memory_info().rss)
                    except psutil.Error:
                        pass
                done.wait(0.2)

        watcher = threading.Thread(target=watch, daemon=True)
        watcher.start()
        G = ox.read_transitions(folder, scheduler="local")
        done.set()
        watcher.join()
        workers_peak = sorted(peaks.values(), reverse=True)
    else:
        G = ox.read_transitions(folder)
    seconds = time.perf_counter() - start
    edges = sorted((s, t, tuple(sorted(d["action_counts"].items()))) for s, t, d in G.edges(data=True))
    digest = hash((tuple(sorted(G.nodes)), tuple(edges)))
    total = sum(n for _, _, d in G.edges(data=True) for n in d["action_counts"].values())
    return {"seconds": seconds, "peak_bytes": memory()[1], "nodes": G.number_of_nodes(),
            "edges": G.number_of_edges(), "transitions": total, "digest": digest,
            "workers_peak": workers_peak[:4]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=10**8)
    parser.add_argument("--files", type=int, default=50)
    parser.add_argument("--states", type=int, default=10**5)
    parser.add_argument("--folder", help="where the data set is written (kept); default: a temporary folder")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--data", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(case_read(args.data, None if args.case == "local" else "local")))
        return
    print(f"load average at start: {load_average():.1f} on {os.cpu_count()} CPUs\n")
    with tempfile.TemporaryDirectory() as tmp:
        folder, gen = write_dataset(args.folder or tmp, args.rows, args.files, args.states)
        size = sum(os.path.getsize(os.path.join(folder, f)) for f in os.listdir(folder))
        print(f"{args.rows:,} rows in {args.files} files ({size / 2**20:,.0f} MiB), "
              f"written in {gen:.1f} s", file=sys.stderr)
        script = os.path.abspath(__file__)
        local = run_case(script, ["--case", "local", "--data", folder])
        dask = run_case(script, ["--case", "dask", "--data", folder])
    same = all(local[k] == dask[k] for k in ("nodes", "edges", "transitions", "digest"))
    rows = [
        ["`read_transitions(DIR)` (local, streaming)", f"{args.rows:,}", fmt_seconds(local["seconds"]),
         f"{args.rows / local['seconds']:,.0f}", fmt_mib(local["peak_bytes"]), "–", "1.00×"],
        ["`read_transitions(DIR, scheduler=\"local\")` (Dask, "
         f"{os.cpu_count()} workers)", f"{args.rows:,}", fmt_seconds(dask["seconds"]),
         f"{args.rows / dask['seconds']:,.0f}", fmt_mib(dask["peak_bytes"]),
         ", ".join(fmt_mib(b) for b in dask["workers_peak"]) or "–",
         fmt_ratio(local["seconds"] / dask["seconds"])],
    ]
    print(markdown_table(["reader", "rows", "seconds", "rows/s", "peak MiB (caller)",
                          "worker peaks MiB", "speed vs local"], rows))
    print(f"\n{local['nodes']:,} states, {local['edges']:,} edges, {local['transitions']:,} "
          f"transitions; same graph: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
