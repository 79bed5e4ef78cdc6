"""Benchmark: OGAHC's ``engine="auto"`` on a small graph that is re-clustered many times.

The paper's agent (the four-room maze, about 470 states) re-clusters with OGAHC every few
hundred steps. Below 20,000 states ``"auto"`` starts with the Python engine; once its
re-clusterings have taken ``AUTO_SWITCH_SECONDS`` in all it moves to the compiled kernels
if they load from Numba's cache without compiling, and later runs in the same process use
them from their first update. Each case runs ``--runs`` agent runs (``run_multitask("ogahc",
rho=10)``, 60 episodes, seeds 0, 1, ...) in one fresh process; the peer is the same loop
with ``engine="python"``, measured in the same run, alternately. Both give the same mean
rewards (checked).

Run from the repository root (the kernels must be in Numba's cache: run any
``engine="numba"`` clustering once before)::

    python benchmarks/bench_online_auto.py [--runs 4] [--repeats 3]
"""
import argparse
import json
import statistics
import subprocess
import sys

from _common import fmt_ratio, fmt_seconds, load_average, markdown_table

CASE = """
import json, sys, time
from ogahc_nx.agents import run_multitask

engine, runs = sys.argv[1], int(sys.argv[2])
times, rewards = [], []
for seed in range(runs):
    t = time.perf_counter()
    rewards.append(run_multitask("ogahc", {"rho": 10, "engine": engine}, seed=seed,
                                 n_episodes=60)["mean_reward"])
    times.append(time.perf_counter() - t)
print(json.dumps({"times": times, "rewards": rewards}))
"""


def run(engine, runs):
    out = subprocess.run([sys.executable, "-c", CASE, engine, str(runs)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    engines = ("auto", "python")
    results = {e: [] for e in engines}
    for _ in range(args.repeats):  # alternately, so that load changes hit both
        for e in engines:
            results[e].append(run(e, args.runs))
    rewards = {e: results[e][0]["rewards"] for e in engines}
    if rewards["auto"] != rewards["python"]:
        raise SystemExit(f"the engines disagree: {rewards}")
    first = {e: statistics.median(r["times"][0] for r in results[e]) for e in engines}
    later = {e: statistics.median(t for r in results[e] for t in r["times"][1:]) for e in engines}
    total = {e: statistics.median(sum(r["times"]) for r in results[e]) for e in engines}
    print(f"{args.runs} OGAHC agent runs (rho = 10, 60 episodes) per process; medians of "
          f"{args.repeats} processes; load average {load_average():.2f}\n")
    rows = [[e, fmt_seconds(first[e]), fmt_seconds(later[e]), fmt_seconds(total[e]),
             fmt_ratio(total[e] / total["python"])] for e in engines]
    print(markdown_table(["engine", "first run", "each later run", "all runs", "ratio to python"],
                         rows))


if __name__ == "__main__":
    main()
