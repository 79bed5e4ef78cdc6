"""Full-scale Figure 2 (Section 4.2): wall time and where the time goes.

Runs ``ogahc_nx.experiments.figure2.online_experiment`` at the paper's scale (50 MDPs,
n = 30,000, OGAHC every 500 steps for 9 values of rho, offline clustering for 60 values
of m) on a process pool, then reports the wall time and the task time per part
(sampling, each rho, offline). With ``--profile`` it also profiles one MDP in-process
and lists the functions with the most own time.

    python benchmarks/bench_figure2.py --workers 2 --out figure2-out [--profile]

The outputs (CSV, JSON, figure) are those of ``ogahc-nx experiment online``.
"""
import argparse
import cProfile
import json
import os
import pstats
import sys
import time

from _common import fmt_seconds, markdown_table


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-mdps", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=None, help="write the experiment's outputs here")
    parser.add_argument("--profile", action="store_true", help="also profile one MDP in-process")
    parser.add_argument("--no-run", action="store_true", help="only the profile")
    args = parser.parse_args(argv)

    from ogahc_nx.experiments.figure2 import online_experiment, online_task, _FULL, EVERY, PSI
    from ogahc_nx.experiments.runner import task_seeds

    report = {"n_mdps": args.n_mdps, "workers": args.workers, "cpus": os.cpu_count()}
    if not args.no_run:
        start = time.perf_counter()
        summary = online_experiment(n_mdps=args.n_mdps, seed=args.seed, workers=args.workers,
                                    out=args.out, progress=True)
        report["wall_seconds"] = time.perf_counter() - start
        report["experiment_seconds"] = summary["timing"]["wall_seconds"]
        parts = summary["timing"]["task_seconds_by_part"]
        total = sum(parts.values())
        report["task_seconds_by_part"] = parts
        rows = [[k, fmt_seconds(v), f"{100 * v / total:.1f} %"] for k, v in parts.items()]
        rows.append(["total task time", fmt_seconds(total), "100 %"])
        print(f"\nFigure 2 at full scale: {args.n_mdps} MDPs, {args.workers} workers, "
              f"{os.cpu_count()} CPUs: wall {fmt_seconds(report['wall_seconds'])} "
              f"(task time {fmt_seconds(total)}, {total / report['experiment_seconds']:.2f} tasks in parallel)\n")
        print(markdown_table(["part (all MDPs)", "task time", "share"], rows, align="lrr"))

    if args.profile:
        params = {"n_mdps": 1, "n_transitions": _FULL["n_transitions"], "every": EVERY, "psi": PSI,
                  "rhos": list(_FULL["rhos"]), "ms": list(range(EVERY, _FULL["n_transitions"] + 1, EVERY))}
        task = {"index": 0, "seq": task_seeds(args.seed, 1)[0], "params": params}
        prof = cProfile.Profile()
        prof.enable()
        online_task(task)
        prof.disable()
        stats = pstats.Stats(prof)
        total = sum(v[2] for v in stats.stats.values())  # own time of every function
        by_module = {}
        for (path, _, name), (_, _, tottime, _, _) in stats.stats.items():
            mod = os.path.basename(path) if path.startswith(os.sep) else path
            by_module[mod] = by_module.get(mod, 0.0) + tottime
        top = sorted(by_module.items(), key=lambda kv: -kv[1])[:10]
        print(f"\nOne MDP in-process under cProfile: {fmt_seconds(total)} of own time; by file:\n")
        print(markdown_table(["file", "own time", "share"],
                             [[m, fmt_seconds(t), f"{100 * t / total:.1f} %"] for m, t in top], align="lrr"))
        report["profile_seconds_by_file"] = dict(top)
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
