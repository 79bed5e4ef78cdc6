"""Benchmark: the agent's steps per second, and the wall time of the Figure 4 sweep.

Part 1 — steps per second of the two-level agent on the 23 x 23 four-room maze over
``--episodes`` episodes (per seed, ``--seeds`` seeds): with the prototype option only
(``none``, the peer), with the eight ground-truth skills (``predefined``) and with skill
discovery (OGAHC rho = 10, LGP t_o = 10: steps/s then includes the discovery's
re-clusterings and cuts).

Part 2 (``--grid``) — one run of ``--runs-episodes`` episodes of every setting of the
Figure 4 grid (seed 0, in-process), and the sweep time this predicts: 15 runs per setting,
spread over 2 workers.

Part 3 (``--summary multitask.json``) — the measured sweep: wall time and task seconds per
strategy from the summary of ``ogahc-nx experiment multitask --workers 2``.

Runs are single-threaded; BLAS is limited to one thread before NumPy is imported.

    python benchmarks/bench_figure4.py                        # part 1
    python benchmarks/bench_figure4.py --grid                 # + part 2 (about 2 minutes)
    python benchmarks/bench_figure4.py --summary results/multitask/multitask.json
"""
import argparse
import json
import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import time  # noqa: E402

from ogahc_nx.agents import run_multitask  # noqa: E402
from ogahc_nx.experiments.figure4 import PARAMETER, settings  # noqa: E402

STEP_CASES = [
    ("none (prototype option only)", "none", {}),
    ("predefined (8 skills)", "predefined", {}),
    ("OGAHC rho=10 (discovery)", "ogahc", {"rho": 10}),
    ("LGP t_o=10 (discovery)", "lgp", {"t_o": 10}),
]


def table(header, rows):
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    line = lambda cells: "| " + " | ".join(str(c).rjust(w) for c, w in zip(cells, widths)) + " |"  # noqa: E731
    print(line(header))
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in rows:
        print(line(r))


def part1(episodes, seeds):
    print(f"\nsteps per second, {episodes} episodes x {seeds} seeds\n")
    rows, peer = [], None
    for label, strategy, params in STEP_CASES:
        steps = seconds = 0
        for seed in range(seeds):
            r = run_multitask(strategy, params, seed=seed, n_episodes=episodes)
            steps, seconds = steps + r["total_steps"], seconds + r["seconds"]
        rate = steps / seconds
        peer = rate if peer is None else peer
        rows.append([label, f"{steps:,}", f"{seconds:.2f}", f"{rate:,.0f}", f"{rate / peer:.2f}x"])
    table(["agent", "steps", "seconds", "steps/s", "vs none"], rows)


def part2(episodes, runs=15, workers=2):
    print(f"\none run of {episodes} episodes per setting (seed 0, in-process)\n")
    rows, total, by = [], 0.0, {}
    for strategy, value in settings():
        name = PARAMETER[strategy]
        tic = time.perf_counter()
        r = run_multitask(strategy, {} if name is None else {name: value}, seed=0, n_episodes=episodes)
        sec = time.perf_counter() - tic
        total += sec
        by[strategy] = by.get(strategy, 0.0) + sec
        rows.append([strategy, "" if name is None else f"{name}={value}", f"{sec:.2f}", f"{r['total_steps']:,}",
                     f"{r['total_steps'] / sec:,.0f}", f"{r['mean_reward']:.1f}"])
    table(["strategy", "setting", "seconds", "steps", "steps/s", "mean reward"], rows)
    print()
    table(["strategy", "seconds (1 run per setting)", "share"],
          [[s, f"{t:.1f}", f"{t / total:.0%}"] for s, t in by.items()])
    print(f"\npredicted sweep: {runs} x {total:.1f} s = {runs * total / 60:.1f} CPU minutes, "
          f"{runs * total / workers / 60:.1f} min wall on {workers} idle workers")


def part3(path):
    with open(path, encoding="utf-8") as f:
        summary = json.load(f)
    t = summary["timing"]
    p = summary["parameters"]
    n = len(summary["settings"]) * p["runs"]
    print(f"\nmeasured sweep ({len(summary['settings'])} settings x {p['runs']} runs x {p['episodes']} episodes, "
          f"workers={t['workers']})\n")
    rows = [[s, f"{sec:.0f}", f"{sec / t['task_seconds_total']:.0%}"] for s, sec in t["task_seconds_by_strategy"].items()]
    rows.append(["all", f"{t['task_seconds_total']:.0f}", "100%"])
    table(["strategy", "task seconds", "share"], rows)
    print(f"\nwall: {t['wall_seconds']:.0f} s = {t['wall_seconds'] / 60:.1f} min for {n} runs "
          f"(task seconds / wall = {t['task_seconds_total'] / t['wall_seconds']:.2f} busy workers)")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300, help="episodes per seed of part 1")
    parser.add_argument("--seeds", type=int, default=2, help="seeds of part 1")
    parser.add_argument("--grid", action="store_true", help="part 2: one run per setting of the grid")
    parser.add_argument("--runs-episodes", type=int, default=1000, help="episodes of the part 2 runs")
    parser.add_argument("--summary", default=None, metavar="JSON", help="part 3: the sweep's multitask.json")
    parser.add_argument("--skip-steps", action="store_true", help="skip part 1")
    args = parser.parse_args(argv)
    if not args.skip_steps:
        part1(args.episodes, args.seeds)
    if args.grid:
        part2(args.runs_episodes)
    if args.summary:
        part3(args.summary)


if __name__ == "__main__":
    main()
