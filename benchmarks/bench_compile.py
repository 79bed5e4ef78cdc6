"""Benchmark: the compiled kernels' first call in a fresh process, cold and warm cache.

``engine="numba"`` compiles the contraction loop (:mod:`ogahc_nx._kernel`) and OGAHC's
SMOOTH kernel (:mod:`ogahc_nx._smooth_kernel`) on their first call with an empty Numba
cache, and loads them from the cache (``cache=True``) in every later process. Each case
runs in its own subprocess with a temporary ``NUMBA_CACHE_DIR``, first with the directory
empty (cold: compiles), then again with what the first left there (warm: loads):

* ``cluster``: ``agglomerative_clustering(G, engine="numba")`` on a 3-state graph;
* ``smooth``: one ``OGAHC(rho=1, engine="numba").update`` on 40 transitions, with the
  clustering kernel already in the cache (its SMOOTH kernel is what compiles);
* ``check``: :func:`ogahc_nx._engine.kernel_cache_is_cold`, the cheap test the command
  line uses to announce the compilation (timed with the kernel modules imported).

Times: importing Numba (and the kernel module), the first call, a second call.

    python benchmarks/bench_compile.py [--repeats 1]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from _common import fmt_seconds, load_average, markdown_table


def case_cluster():
    import ogahc_nx as ox

    G = ox.transition_graph([(0, 0, 1), (1, 0, 2), (2, 0, 0)])
    start = time.perf_counter()
    from ogahc_nx import _engine, _kernel  # noqa: F401  (imports Numba)

    imported = time.perf_counter()
    cold = _engine.kernel_cache_is_cold("cluster")
    checked = time.perf_counter()
    ox.agglomerative_clustering(G, psi=0, engine="numba")
    first = time.perf_counter()
    ox.agglomerative_clustering(G, psi=0, engine="numba")
    second = time.perf_counter()
    return {"import": imported - start, "check": checked - imported, "cold": cold,
            "first": first - checked, "second": second - first}


def case_smooth():
    import numpy as np

    import ogahc_nx as ox

    rng = np.random.default_rng(0)
    T = [(int(s), int(a), int((s + rng.integers(-1, 2)) % 12))
         for s, a in zip(rng.integers(0, 12, 40), rng.integers(0, 3, 40))]
    start = time.perf_counter()
    from ogahc_nx import _engine, _kernel, _smooth_kernel  # noqa: F401

    imported = time.perf_counter()
    cold = _engine.kernel_cache_is_cold("smooth")
    checked = time.perf_counter()
    ox.OGAHC(rho=1, engine="numba").update(T)
    first = time.perf_counter()
    ox.OGAHC(rho=1, engine="numba").update(T)
    second = time.perf_counter()
    return {"import": imported - start, "check": checked - imported, "cold": cold,
            "first": first - checked, "second": second - first}


CASES = {"cluster": case_cluster, "smooth": case_smooth}


def run(case, cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    out = subprocess.run([sys.executable, os.path.abspath(__file__), "--case", case], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="cold/warm pairs per case")
    parser.add_argument("--case", choices=sorted(CASES), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(CASES[args.case]()))
        return
    print(f"load average at start: {load_average():.1f} on {os.cpu_count()} CPUs; "
          f"medians of {args.repeats}\n")
    runs = {}
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory() as cache:
            for case in ("cluster", "smooth"):
                for state in ("cold", "warm"):
                    runs.setdefault((case, state), []).append(run(case, cache))
    rows = []
    for (case, state), results in runs.items():
        med = {k: statistics.median(r[k] for r in results)
               for k in ("import", "check", "first", "second")}
        rows.append([case, state, str(all(r["cold"] == (state == "cold") for r in results)),
                     fmt_seconds(med["import"]), fmt_seconds(med["check"]),
                     fmt_seconds(med["first"]), fmt_seconds(med["second"])])
    print(markdown_table(["case", "cache", "detected", "import Numba + kernel s", "cold check s",
                          "first call s", "second call s"], rows))


if __name__ == "__main__":
    main()
