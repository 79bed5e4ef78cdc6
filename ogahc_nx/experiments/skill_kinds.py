r"""Which kinds of skill help the Figure 4 agent: door skills, terminal-state skills, both.

An analysis next to Figure 4 (:mod:`ogahc_nx.experiments.figure4`), on the same agent,
maze and seeds. OGAHC's skill prototypes (Section 3.5) are of two kinds: one skill per
bottleneck ("go through this door") and one per terminal state ("go to this goal");
the predefined skills are both kinds for the maze's doors and goals. Şimşek et al.'s LGP
(L-Cut) makes bottleneck skills only. Settings, each on the deterministic and on the
slippery maze (``slips``):

* ``none`` and ``predefined`` (both kinds): the two references of the gain share;
* ``predefined, door skills only`` (``terminal_skills=False``);
* ``LGP`` at one :math:`t_o` (L-Cut as published: subgoals only);
* ``LGP + terminal-state skills`` (``LGPDiscovery(terminal_skills=True)``: not in either
  paper; the same kind of skill the clusterings get).

Run ``r`` of a setting has the agent seed of run ``r`` of the same strategy and value in
the Figure 4 sweep with the same master seed, so the rows are paired with it (the
``none``, ``predefined`` and LGP rows are the sweep's own numbers).

``ogahc-nx experiment skill-kinds --out DIR`` writes ``skill_kinds.json`` (mean ± SEM of
the average reward per episode and the share of the gain per setting and maze),
``skill_kinds_runs.csv`` and ``skill_kinds.png``.
"""
import time

import numpy as np

from ..errors import ParameterError
from ..validation import check_arguments
from .figure4 import multitask_task
from .runner import add_runner_arguments, mean_sem, new_figure, run_tasks, task_seeds, task_store, write_experiment_outputs

__all__ = ["skill_kinds_experiment", "SETTINGS"]

DESCRIPTION = "Figure 4's agent with door skills, terminal-state skills or both (predefined and LGP)"

#: ``(label, strategy, uses_t_o, extra parameters)`` of each setting.
SETTINGS = (
    ("none", "none", False, {}),
    ("predefined", "predefined", False, {}),
    ("predefined, door skills only", "predefined", False, {"terminal_skills": False}),
    ("LGP", "lgp", True, {}),
    ("LGP + terminal-state skills", "lgp", True, {"terminal_skills": True}),
)


def skill_kinds_experiment(*, runs=15, episodes=1000, t_o=20, slips=(0.0, 0.175), seed=0, out=None,
                           workers=None, scheduler=None, progress=True, resume=False):
    """Run the analysis; write its CSV, JSON summary and figure into ``out``.

    Parameters
    ----------
    runs, episodes : int
        Runs per setting and maze, episodes per run (Figure 4: 15 and 1,000).
    t_o : int, default 20
        LGP's minimum number of visits (the best setting of the deterministic sweep).
    slips : sequence of float, default (0.0, 0.175)
        The mazes (see :class:`~ogahc_nx.envs.FourRoomMaze`).
    seed, out, workers, scheduler, progress, resume :
        As for :func:`~ogahc_nx.experiments.figure4.multitask_experiment`.

    Returns
    -------
    dict
        ``{"parameters", "mazes": [{"slip", "settings": [{"label", "reward",
        "gain_share"}, ...]}], "timing", ...}``.

    Examples
    --------
    >>> from ogahc_nx.experiments.skill_kinds import skill_kinds_experiment
    >>> s = skill_kinds_experiment(runs=1, episodes=3, slips=(0.0,), workers=1, progress=False)
    >>> [e["label"] for e in s["mazes"][0]["settings"]][:3]
    ['none', 'predefined', 'predefined, door skills only']
    """
    runs, episodes, t_o = check_arguments("skill_kinds_experiment", runs=runs, episodes=episodes,
                                          t_o=t_o).values()
    slips = [float(p) for p in slips]
    if not slips or not all(0.0 <= p <= 1.0 for p in slips):
        raise ParameterError(f"slips must be probabilities in [0, 1], got {slips!r}", "slips")
    params = {"runs": runs, "episodes": episodes, "t_o": t_o, "slips": slips,
              "settings": [{"label": lab, "strategy": st, "params": extra} for lab, st, _, extra in SETTINGS]}
    seqs = task_seeds(seed, runs)
    tasks = [{"strategy": st, "value": t_o if uses else None, "run": i, "seq": seqs[i],
              "episodes": episodes, "slip": slip, "params": extra, "label": label}
             for slip in slips for label, st, uses, extra in SETTINGS for i in range(runs)]
    start = time.perf_counter()
    results = run_tasks(multitask_task, tasks, workers=workers, scheduler=scheduler, progress=progress,
                        desc="skill kinds (runs)",
                        store=task_store(out, "skill_kinds", params, seed, resume=resume))
    wall = time.perf_counter() - start
    rows = [{"slip": t["slip"], "setting": t["label"], **r["row"]} for t, r in zip(tasks, results)]
    summary = {"experiment": "skill_kinds", "parameters": params, "mazes": _summaries(rows, slips),
               "timing": {"wall_seconds": wall, "task_seconds_total": sum(r["seconds"] for r in rows),
                          "workers": workers, "scheduler": scheduler}}
    if out is not None:
        write_experiment_outputs(out, "skill_kinds", summary, tables=[("skill_kinds_runs.csv", rows)],
                      figures=[("skill_kinds.png", plot_skill_kinds(summary))], seed=seed)
    return summary


def _summaries(rows, slips):
    mazes = []
    for slip in slips:
        scores = {label: [r["mean_reward"] for r in rows if r["slip"] == slip and r["setting"] == label]
                  for label, *_ in SETTINGS}
        none, best = np.mean(scores["none"]), np.mean(scores["predefined"])
        settings = [{"label": label, "reward": mean_sem(scores[label]),
                     "gain_share": float((np.mean(scores[label]) - none) / (best - none)) if best != none else None}
                    for label, *_ in SETTINGS]
        mazes.append({"slip": slip, "settings": settings})
    return mazes


def plot_skill_kinds(summary):
    """Bars: the share of the gain of each setting, one group per maze (SEM as error bars)."""
    fig, ax = new_figure(figsize=(7.5, 3.8), layout="constrained")
    labels = [label for label, *_ in SETTINGS][2:]
    width = 0.8 / len(summary["mazes"])
    for k, maze in enumerate(summary["mazes"]):
        entries = {e["label"]: e for e in maze["settings"]}
        gain = entries["predefined"]["reward"]["mean"] - entries["none"]["reward"]["mean"]
        shares = [entries[lab]["gain_share"] for lab in labels]
        errors = [(entries[lab]["reward"]["sem"] or 0.0) / abs(gain) if gain else 0.0 for lab in labels]
        x = np.arange(len(labels)) + (k - (len(summary["mazes"]) - 1) / 2) * width
        ax.bar(x, shares, width, yerr=errors, capsize=3, label=f"slip {maze['slip']:g}")
    ax.axhline(1.0, color="tab:orange", linestyle="--", linewidth=1, label="predefined (both kinds)")
    ax.axhline(0.0, color="0.3", linestyle="--", linewidth=1, label="no skills")
    ax.set_xticks(np.arange(len(labels)), labels, fontsize=8)
    ax.set_ylabel("share of the gain of predefined skills")
    p = summary["parameters"]
    ax.set_title(f"door skills, terminal-state skills, both (LGP t_o = {p['t_o']}; "
                 f"mean ± SEM over {p['runs']} runs of {p['episodes']:,} episodes)", fontsize=9)
    ax.legend(fontsize=8)
    return fig


def add_arguments(parser):
    add_runner_arguments(parser)
    parser.add_argument("--runs", type=int, default=None, metavar="N", help="runs per setting (default 15; 2 with --quick)")
    parser.add_argument("--episodes", type=int, default=None, metavar="N",
                        help="episodes per run (default 1000; 20 with --quick)")
    parser.add_argument("--t-o", type=int, default=20, metavar="N", help="LGP's t_o (default 20)")
    parser.add_argument("--slips", default="0,0.175", metavar="LIST",
                        help="the mazes' slip probabilities, comma-separated (default 0,0.175)")
    return parser


def run(args):
    try:
        slips = [float(x) for x in args.slips.split(",") if x.strip()]
    except ValueError:
        raise ParameterError(f"--slips must be comma-separated numbers, got {args.slips!r}") from None
    runs = args.runs if args.runs is not None else (2 if args.quick else 15)
    episodes = args.episodes if args.episodes is not None else (20 if args.quick else 1000)
    return skill_kinds_experiment(runs=runs, episodes=episodes, t_o=args.t_o, slips=slips, seed=args.seed,
                                  out=args.out, workers=args.workers, scheduler=args.scheduler,
                                  progress=args.progress, resume=args.resume)
