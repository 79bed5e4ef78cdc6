"""Benchmark: starting the experiment runner's local process pool, fork server against spawn.

Every ``run_tasks(..., workers=N)`` call opens a pool. A spawned worker is a fresh
interpreter that imports NumPy, SciPy, NetworkX and the package before its first task; a
worker forked from the runner's preloaded fork server (``make_executor``, where the
platform has one) starts with all of that imported. Each case opens ``--pools`` pools of
``--workers`` workers in a fresh process and runs four trivial tasks of
``ogahc_nx.experiments.figure1`` on each, so the time is the pools' start-up; the peer is
the same loop with spawned workers, measured in the same run, alternately.

Run from the repository root::

    python benchmarks/bench_pool_start.py [--pools 5] [--workers 2] [--repeats 5]
"""
import argparse
import statistics
import subprocess
import sys
import time

from _common import fmt_ratio, fmt_seconds, load_average, markdown_table

CASE = """
import sys, time, multiprocessing
from concurrent.futures import ProcessPoolExecutor
from ogahc_nx.experiments import runner
from ogahc_nx.experiments.figure1 import score

def main(method, pools, workers):
    t = time.perf_counter()
    for _ in range(pools):
        if method == "spawn":
            ctx = multiprocessing.get_context("spawn")
            with runner._environment(runner.SINGLE_THREAD_ENV):
                with ProcessPoolExecutor(workers, mp_context=ctx) as ex:
                    list(ex.map(score, [[{1}]] * 4, [[{1}]] * 4, [[1]] * 4))
        else:
            with runner.make_executor(workers=workers) as ex:
                list(ex.map(score, [[{1}]] * 4, [[{1}]] * 4, [[1]] * 4))
    print(time.perf_counter() - t)

if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
"""


def run(method, pools, workers):
    out = subprocess.run([sys.executable, "-c", CASE, method, str(pools), str(workers)],
                         capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pools", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    times = {"runner (fork server)": [], "spawn": []}
    for _ in range(args.repeats):  # alternately, so that load changes hit both
        times["runner (fork server)"].append(run("runner", args.pools, args.workers))
        times["spawn"].append(run("spawn", args.pools, args.workers))
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"{args.pools} pools of {args.workers} workers, 4 tasks each; medians of {args.repeats}; "
          f"load average {load_average():.2f}\n")
    rows = [[k, fmt_seconds(med[k]), fmt_seconds(med[k] / (args.pools * args.workers)),
             fmt_ratio(med[k] / med["spawn"])] for k in times]
    print(markdown_table(["start method", "total", "per worker", "ratio to spawn"], rows))


if __name__ == "__main__":
    main()
