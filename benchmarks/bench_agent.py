"""Steps per second of the two-level agent, with and without skills, and run times.

Part 1 times the agent's inner loop on the 23 x 23 four-room maze: ``--episodes``
episodes with only the prototype option, and with the eight ground-truth skill
prototypes ("predefined"). Part 2 times one complete run (``run_multitask``) per
discovery strategy, the unit an experiment runner fans out over processes.

A run is single-threaded. Limit the BLAS thread pool (LGP's eigensolver, the
clustering's NumPy) to one thread per process, or parallel runs oversubscribe the cores;
this script does so before importing NumPy.

Run from the repository root::

    python benchmarks/bench_agent.py                      # steps/s, 300 episodes
    python benchmarks/bench_agent.py --runs 1000          # plus one 1000-episode run per strategy
    python benchmarks/bench_agent.py --slip 0.175         # the slippery maze (random moves)
"""
import argparse
import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import time  # noqa: E402

from ogahc_nx.agents import run_multitask  # noqa: E402
from ogahc_nx.envs import FourRoomMaze  # noqa: E402

#: One parameter setting per strategy for part 2 (the paper's best or a middle value).
SETTINGS = [
    ("none", {}),
    ("predefined", {}),
    ("ogahc", {"rho": 10}),
    ("offline", {"m": 30000}),
    ("lgp", {"t_o": 10}),
]


def steps_per_second(strategy, episodes, seed, slip=0.0):
    r = run_multitask(strategy, seed=seed, n_episodes=episodes, env=FourRoomMaze(slip=slip))
    return r["total_steps"], r["seconds"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300, help="episodes for the steps/s table")
    parser.add_argument("--seeds", type=int, default=2, help="seeds per row")
    parser.add_argument("--runs", type=int, default=0, help="episodes of the per-strategy runs (0: skip)")
    parser.add_argument("--slip", type=float, default=0.0, help="the maze's slip probability (default 0)")
    args = parser.parse_args(argv)

    print(f"agent steps per second ({args.episodes} episodes, {args.seeds} seeds, slip {args.slip:g})")
    print(f"{'skills':<22}{'steps':>10}{'seconds':>10}{'steps/s':>12}{'vs none':>9}")
    peer = None
    for label, strategy in [("none (prototype only)", "none"), ("predefined (8 skills)", "predefined")]:
        steps = seconds = 0
        for seed in range(args.seeds):
            n, t = steps_per_second(strategy, args.episodes, seed, args.slip)
            steps, seconds = steps + n, seconds + t
        rate = steps / seconds
        peer = peer or rate
        print(f"{label:<22}{steps:>10}{seconds:>10.2f}{rate:>12,.0f}{rate / peer:>9.2f}")

    if args.runs:
        print(f"\none run of {args.runs} episodes per strategy (seed 0)")
        print(f"{'strategy':<12}{'params':<16}{'seconds':>9}{'steps':>10}{'mean reward':>13}{'skills':>8}")
        for strategy, params in SETTINGS:
            tic = time.perf_counter()
            r = run_multitask(strategy, params, seed=0, n_episodes=args.runs, env=FourRoomMaze(slip=args.slip))
            wall = time.perf_counter() - tic
            print(
                f"{strategy:<12}{str(params):<16}{wall:>9.2f}{r['total_steps']:>10}"
                f"{r['mean_reward']:>13.1f}{r['n_skills'][-1]:>8}"
            )


if __name__ == "__main__":
    main()
