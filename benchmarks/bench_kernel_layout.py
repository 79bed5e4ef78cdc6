"""A/B of the kernel's pair layout: flags in the float64 pair table (A) or in an int8 array (B).

The pairs' flags stopped being stored in float64 where this was speed-neutral. "A" is the
kernel before the change, read from git (``--baseline``, default bfdd5d22fdb1: one row of 6
float64 per pair, the flags in it), "B" the package's kernel (one row of 5 float64 per
pair, the flags in an int8 array beside it).
Both run Algorithm 1 (ψ = -0.075, off-policy N̂cut) on the weights of the same cluster grid,
alternately, in one process; the table gives medians and B / A, and checks that the merges
are the same bit for bit. Run from the repository root::

    python benchmarks/bench_kernel_layout.py                 # 10^5 states, 7 repeats
    python benchmarks/bench_kernel_layout.py --states 1000000 --repeats 3

Needs the ``fast`` extra (Numba) and a git checkout (for the baseline).
"""
import argparse
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _common import load_average, markdown_table  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--baseline", default="bfdd5d22fdb1",
                        help="the commit whose ogahc_nx/_kernel.py is layout A")
    args = parser.parse_args(argv)
    import ogahc_nx as ox
    from ogahc_nx import _kernel as B
    from bench_clustering import load_instance, write_instance

    folder = tempfile.mkdtemp()
    baseline = os.path.join(folder, "_kernel_baseline.py")
    with open(baseline, "wb") as f:
        f.write(subprocess.run(["git", "show", f"{args.baseline}:ogahc_nx/_kernel.py"], check=True,
                               capture_output=True, cwd=HERE).stdout)
    spec = importlib.util.spec_from_file_location("_kernel_baseline", baseline)
    A = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(A)
    if args.states >= 10**6:
        from bench_engine import write_large_instance
        path = write_large_instance(args.states, folder)[0]
    else:
        path = write_instance(args.states, folder)[0]
    G, _, _ = load_instance(path)
    agg = ox.Agglomeration(G)
    I, J, W, volume = agg._edges
    labels = np.zeros((0, agg.n), dtype=np.int64)

    def run(module):
        kernel = module.Kernel(agg.n, I, J, W, volume, "ncut", labels)
        start = time.perf_counter()
        kernel.run(-0.075, None)
        return time.perf_counter() - start, kernel

    for module in (A, B):  # compile or load both first
        run(module)
    times = {"A": [], "B": []}
    for _ in range(args.repeats):
        for name, module in (("A", A), ("B", B)):
            t, kernel = run(module)
            times[name].append(t)
            merges = kernel.merges()
            times.setdefault(name + "_merges", (merges[0].tobytes(), merges[1].tobytes()))
    a, b = statistics.median(times["A"]), statistics.median(times["B"])
    print(f"load average at start: {load_average()}; medians of {args.repeats}\n")
    print(markdown_table(
        ["states", "pairs layout A: flags in float64 s", "layout B: int8 flags s", "B / A", "same merges"],
        [[f"{agg.n:,}", f"{a:.3f}", f"{b:.3f}", f"{b / a:.3f}", str(times["A_merges"] == times["B_merges"])]]))


if __name__ == "__main__":
    main()
