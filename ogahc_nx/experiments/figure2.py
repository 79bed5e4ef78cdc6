r"""Figure 2 (Section 4.2): OGAHC against offline clustering, over time.

For each of ``n_mdps`` random cluster-grid MDPs (the same MDPs as
:mod:`ogahc_nx.experiments.figure1` for the same seed), one trajectory of n = 30,000
transitions of a uniformly random agent (:math:`\epsilon_{decay} = 0`, :math:`\chi = 0`) is
sampled. On it

* OGAHC (off-policy N̂cut, :math:`\psi = -0.075`, all four actions smoothed) re-clusters
  every 500 steps, for each :math:`\rho \in \{0, 1, 2, 4, 6, 10, 15, 20, 30\}`;
* offline clustering (Algorithm 1, same linkage and ψ, no smoothing) runs once, after
  :math:`m \in \{500, 1000, \dots, 30000\}` transitions, with all m of them.

Scoring conventions (the paper is silent; these reproduce its offline numbers): the
accordance with the ground truth is measured over all :math:`|S| = 400` states every 500
steps, at t = 500, 1000, …, 30,000, right after the clustering of that step; before any
clustering exists (offline, t < m) the state space counts as one cluster; states not yet
visited when a clustering is made form one extra cluster. The *average accordance* of a
setting is the mean over those 60 measurements. The CSV also holds the adjusted Rand index
of every measurement (same conventions; one cluster scores 0), and the summary its
average per setting (``average_adjusted_rand_index``). States are grid coordinates, so SMOOTH's
"k nearest neighbours" are Euclidean neighbours on the grid (ties by state order).
"""
import time

import numpy as np

from ..errors import ParameterError
from ..validation import check_arguments
from ..agglomerative import agglomerative_clustering
from ..linkages import PAPER_PSI
from ..online import OGAHC
from ..sample_graph import add_transitions, transition_graph
from .figure1 import cluster_grid_mdp, score, score_adjusted, trajectory
from .runner import (
    add_runner_arguments,
    mean_sem,
    new_figure,
    run_tasks,
    task_seeds,
    task_store,
    ttest_pvalue,
    write_experiment_outputs,
)

__all__ = ["online_experiment", "plot_online", "RHOS", "PAPER"]

DESCRIPTION = "Figure 2: OGAHC (every 500 steps, several rho) vs offline clustering after m steps"

RHOS = (0, 1, 2, 4, 6, 10, 15, 20, 30)
PSI = PAPER_PSI
EVERY = 500
N_TRANSITIONS = 30000
#: The offline m the paper compares OGAHC with.
REFERENCE_M = 4500

#: What the paper states about Figure 2 (Section 4.2).
PAPER = {
    "best_offline_m": 4500,
    "best_offline_average_accordance": 0.81,
    "best_rho": 1,
    "ogahc_rho1_average_accordance": 0.91,
    "ogahc_better_than_offline_m4500": "for every 0 <= rho <= 6 (p < 0.019)",
}

_QUICK = {"n_mdps": 3, "n_transitions": 3000, "rhos": (0, 1, 4)}
_FULL = {"n_mdps": 50, "n_transitions": N_TRANSITIONS, "rhos": RHOS}


def online_task(task):
    """All settings of one MDP: ``{"rows": [...], "seconds": {...}, "self_accordance": float}``."""
    index, seq, p = task["index"], task["seq"], task["params"]
    t0 = time.perf_counter()
    mdp = cluster_grid_mdp(seq, 0.0)
    T = trajectory(mdp, seq, p["n_transitions"], epsilon_decay=0.0)
    D = mdp.decode_transitions(T)  # coordinates: SMOOTH's nearest neighbours are on the grid
    truth, states = mdp.ground_truth, mdp.states
    every, n = p["every"], p["n_transitions"]
    times = list(range(every, n + 1, every))
    one_cluster = score([frozenset(states)], truth, states)
    one_cluster_adjusted = score_adjusted([frozenset(states)], truth, states)
    seconds = {"sampling": time.perf_counter() - t0}
    rows = []
    for rho in p["rhos"]:
        start = time.perf_counter()
        clusterer = OGAHC(criterion="ncut", psi=p["psi"], rho=rho, actions=mdp.actions)
        for t in times:
            P = clusterer.update(D[t - every:t])
            rows.append({"mdp": index, "method": "ogahc", "rho": rho, "m": None, "t": t,
                         "accordance": score(P, truth, states), "n_clusters": len(P),
                         "adjusted_rand_index": score_adjusted(P, truth, states)})
        seconds[f"ogahc_rho_{rho:g}"] = time.perf_counter() - start
    start = time.perf_counter()
    # offline_clustering(D, m) for every m, with one graph grown from m to m' instead of
    # a new graph from all m transitions each time (the same graph, the same partition).
    G, seen = None, 0
    for m in p["ms"]:
        if G is None or m < seen:
            G = transition_graph(D[:m])
        else:
            add_transitions(G, D[seen:m])
        seen = m
        P = agglomerative_clustering(G, psi=p["psi"], criterion="ncut")
        acc, k, ari = score(P, truth, states), len(P), score_adjusted(P, truth, states)
        for t in times:
            before = t < m
            rows.append({"mdp": index, "method": "offline", "rho": None, "m": m, "t": t,
                         "accordance": one_cluster if before else acc, "n_clusters": 1 if before else k,
                         "adjusted_rand_index": one_cluster_adjusted if before else ari})
    seconds["offline"] = time.perf_counter() - start
    return {"rows": rows, "seconds": seconds, "self_accordance": score(truth, truth, states)}


def online_experiment(*, n_mdps=None, seed=0, quick=False, n_transitions=None, rhos=None, ms=None,
                      psi=PSI, every=EVERY, out=None, workers=None, scheduler=None, progress=True,
                      resume=False):
    r"""Run the Figure 2 experiment; write ``online.csv``, ``online.json``, ``figure2.png``.

    Parameters
    ----------
    n_mdps : int, optional
        Number of random MDPs (default 50; 3 with ``quick``).
    seed : int, default 0
        Master seed; MDP ``i`` and its trajectory depend on ``(seed, i)`` only.
    quick : bool, default False
        A small run (3 MDPs, n = 3,000, ρ ∈ {0, 1, 4}) for a first look and for tests.
    n_transitions : int, optional
        n (default 30,000); a multiple of ``every``.
    rhos : sequence of float, optional
        The ρ values of OGAHC (default :data:`RHOS`).
    ms : sequence of int, optional
        The offline m values (default every multiple of ``every`` up to n).
    psi : float, default -0.075
    every : int, default 500
        Re-clustering and measurement interval.
    out : path-like, optional
        Output directory; nothing is written without it.
    workers, scheduler :
        Where to run (see :func:`ogahc_nx.experiments.run_tasks`).
    progress : bool, default True
    resume : bool, default False
        With ``out``: every finished task's result is kept in ``out/.tasks`` as it
        completes; ``resume=True`` reuses those of an interrupted run with the same
        parameters and seed (outputs byte-identical to an uninterrupted run's) and
        refuses those of other parameters.

    Returns
    -------
    dict
        The summary written to ``online.json``: per setting (OGAHC per ρ, offline per m)
        the accordance curve over time and the average accordance (mean, SEM, n over
        the MDPs), the best ρ and m, t-test p-values of the paper's comparisons, the
        parameters, timing, seed and ``"outputs"``.

    Raises
    ------
    ValueError
        If ``n_mdps``, ``n_transitions`` or ``every`` is not a positive int, or
        ``n_transitions`` is not a multiple of ``every``.

    Examples
    --------
    A tiny run (2 MDPs, 1,000 transitions, ρ ∈ {0, 1}, m ∈ {500, 1000}), in memory:

    >>> from ogahc_nx.experiments.figure2 import online_experiment
    >>> s = online_experiment(n_mdps=2, n_transitions=1000, rhos=(0, 1), ms=(500, 1000),
    ...                       workers=1, progress=False)
    >>> s["times"], s["best_rho"], s["best_offline_m"]
    ([500, 1000], 1, 500)
    >>> avg = s["average_accordance"]
    >>> round(avg["ogahc"]["1"]["mean"], 2), round(avg["offline"]["500"]["mean"], 2)
    (0.6, 0.52)
    >>> online_experiment(n_transitions=1200)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: n_transitions (1200) must be a multiple of every (500)
    """
    defaults = _QUICK if quick else _FULL
    n_mdps = defaults["n_mdps"] if n_mdps is None else n_mdps
    n_transitions = defaults["n_transitions"] if n_transitions is None else n_transitions
    rhos = defaults["rhos"] if rhos is None else rhos
    n_mdps, n_transitions, every = check_arguments(
        "online_experiment", n_mdps=n_mdps, n_transitions=n_transitions, every=every).values()
    if n_transitions % every:
        raise ParameterError(f"n_transitions ({n_transitions}) must be a multiple of {{every}} ({every})",
                             ("n_transitions", "every"))
    ms = list(range(every, n_transitions + 1, every)) if ms is None else [int(m) for m in ms]
    params = {
        "n_mdps": n_mdps, "n_transitions": n_transitions, "every": every, "psi": float(psi),
        "rhos": [r for r in rhos], "ms": ms, "epsilon_decay": 0.0, "chi": 0.0,
        "criterion": "ncut", "weights": "off_policy", "neighbors": "euclidean (grid coordinates)",
        "quick": bool(quick),
        "scoring": ("accordance over all 400 states at t = every, 2 every, ..., n after that step's "
                    "clustering; no clustering yet = one cluster; unvisited states = one extra cluster"),
    }
    tasks = [{"index": i, "seq": s, "params": params} for i, s in enumerate(task_seeds(seed, n_mdps))]
    start = time.perf_counter()
    results = run_tasks(online_task, tasks, workers=workers, scheduler=scheduler, progress=progress,
                        desc="Figure 2 (MDPs)",
                        store=task_store(out, "online", params, seed, resume=resume))
    wall = time.perf_counter() - start
    rows = [r for res in results for r in res["rows"]]
    summary = summarize_online(rows, params)
    summary["checks"] = {"ground_truth_self_accordance": min(res["self_accordance"] for res in results)}
    task_seconds = {}
    for res in results:
        for k, v in res["seconds"].items():
            task_seconds[k] = task_seconds.get(k, 0.0) + v
    summary["timing"] = {"wall_seconds": wall, "task_seconds_total": sum(task_seconds.values()),
                         "task_seconds_by_part": task_seconds, "workers": workers, "scheduler": scheduler}
    if out is not None:
        write_experiment_outputs(out, "online", summary, tables=[("online.csv", rows)],
                      figures=[("figure2.png", plot_online(summary))], seed=seed)
    summary["seed"] = seed
    return summary


def _averages(rows, column):
    """Per setting, mean ± SEM over the MDPs of each MDP's average of ``column`` over time."""
    per = {}
    for r in rows:
        per.setdefault(_setting(r), {}).setdefault(r["mdp"], []).append(r[column])
    out = {"ogahc": {}, "offline": {}}
    for (method, value), by_mdp in per.items():
        out[method][f"{value:g}"] = mean_sem([np.mean(by_mdp[i]) for i in sorted(by_mdp)])
    return out


def _setting(row):
    return ("ogahc", row["rho"]) if row["method"] == "ogahc" else ("offline", row["m"])


def summarize_online(rows, params):
    """Curves (mean ± SEM per t), average accordance per setting, and the paper's comparisons."""
    per = {}  # setting -> mdp -> list of (t, accordance)
    for r in rows:
        per.setdefault(_setting(r), {}).setdefault(r["mdp"], []).append((r["t"], r["accordance"]))
    times = list(range(params["every"], params["n_transitions"] + 1, params["every"]))
    curves, averages, avg_values = {"ogahc": {}, "offline": {}}, {"ogahc": {}, "offline": {}}, {}
    for (method, value), by_mdp in per.items():
        mdps = sorted(by_mdp)
        matrix = np.array([[a for _, a in sorted(by_mdp[i])] for i in mdps])  # (n_mdps, n_times)
        stats = [mean_sem(matrix[:, j]) for j in range(matrix.shape[1])]
        key = f"{value:g}"
        curves[method][key] = {"mean": [s["mean"] for s in stats], "sem": [s["sem"] for s in stats]}
        avg = matrix.mean(axis=1)
        avg_values[(method, value)] = avg
        averages[method][key] = mean_sem(avg)
    best_m = max(params["ms"], key=lambda m: averages["offline"][f"{m:g}"]["mean"])
    best_rho = max(params["rhos"], key=lambda r: averages["ogahc"][f"{r:g}"]["mean"])
    comparisons = {}
    references = {"best_offline_m": best_m}
    if REFERENCE_M in params["ms"]:
        references[f"offline_m{REFERENCE_M}"] = REFERENCE_M
    for label, m in references.items():
        ref = avg_values[("offline", m)]
        comparisons[f"ogahc_vs_{label}"] = {
            "m": m,
            "p_values": {f"{r:g}": ttest_pvalue(avg_values[("ogahc", r)], ref) for r in params["rhos"]},
            "ogahc_better": {f"{r:g}": bool(avg_values[("ogahc", r)].mean() > ref.mean()) for r in params["rhos"]},
        }
    claim = None
    if f"ogahc_vs_offline_m{REFERENCE_M}" in comparisons:
        c = comparisons[f"ogahc_vs_offline_m{REFERENCE_M}"]
        claim = {r: bool(c["ogahc_better"][r] and c["p_values"][r] is not None and c["p_values"][r] < 0.019)
                 for r in c["p_values"] if float(r) <= 6}
    return {
        "experiment": "online", "figure": 2, "parameters": params, "times": times,
        "average_accordance": averages, "curves": curves,
        "best_offline_m": best_m, "best_rho": best_rho, "comparisons": comparisons,
        "average_adjusted_rand_index": _averages(rows, "adjusted_rand_index"),
        "claims": {f"ogahc_significantly_better_than_offline_m{REFERENCE_M}_for_rho_le_6": claim},
        "paper": PAPER,
    }


# -- the figure --------------------------------------------------------------------------------
def _transform(a):
    return -np.log10(np.clip(1.0 - np.asarray(a, dtype=float), 1e-3, None))


def _inverse(z):
    return 1.0 - 10.0 ** (-np.asarray(z, dtype=float))


def _pick(values, wanted):
    got = [v for v in wanted if v in values]
    if len(got) < min(3, len(values)):
        idx = np.unique(np.linspace(0, len(values) - 1, min(4, len(values))).round().astype(int))
        got = [values[i] for i in idx]
    return got


def plot_online(summary, *, rhos=(0, 1, 6, 30), ms=(1000, 4500, 15000)):
    """Figure 2 from a summary.

    Upper panel: accordance over time for a few ρ (OGAHC, solid) and a few m (offline,
    dashed), mean ± SEM, drawn as steps (a clustering holds until the next one), y axis stretched towards 1 (:math:`-\\log_{10}(1 - acc)`, as the
    paper's "non-linearly transformed" axis). Lower panel: average accordance over the
    run against ρ (bottom axis) and m (top axis), mean ± SEM.

    Parameters
    ----------
    summary : dict
        A summary of :func:`online_experiment` (or read back from ``online.json``).
    rhos, ms : sequences of numbers
        The ρ and m whose curves the upper panel shows, those of them the summary has;
        if that leaves fewer than three (or, in a summary with fewer than three, not
        all), up to four evenly spread values of the summary instead.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from ogahc_nx.experiments.figure2 import online_experiment, plot_online
    >>> s = online_experiment(n_mdps=2, n_transitions=1000, rhos=(0, 1), ms=(500, 1000),
    ...                       workers=1, progress=False)
    >>> fig = plot_online(s)
    >>> for ax in fig.axes:
    ...     print(ax.get_xlabel())
    steps
    $\\rho$ (OGAHC)
    m (offline clustering)
    >>> plt.close(fig)
    """
    import matplotlib

    p = summary["parameters"]
    times = np.asarray(summary["times"])
    fig, (up, low) = new_figure(2, 1, figsize=(6.5, 8.0))
    up.set_yscale("function", functions=(_transform, _inverse))
    cmap = matplotlib.colormaps["viridis"]
    shown_rhos = _pick(p["rhos"], rhos)
    for j, r in enumerate(shown_rhos):
        c = summary["curves"]["ogahc"][f"{r:g}"]
        color = cmap(j / max(1, len(shown_rhos) - 1) * 0.85)
        up.errorbar(times, c["mean"], yerr=[s or 0.0 for s in c["sem"]], color=color, linewidth=1.2,
                    elinewidth=0.6, capsize=0, drawstyle="steps-post", label=rf"OGAHC $\rho = {r:g}$")
    shown_ms = _pick(p["ms"], ms)
    for j, m in enumerate(shown_ms):
        c = summary["curves"]["offline"][f"{m:g}"]
        color = matplotlib.colormaps["autumn"](j / max(1, len(shown_ms) - 1) * 0.7)
        up.errorbar(times, c["mean"], yerr=[s or 0.0 for s in c["sem"]], color=color, linestyle="--",
                    linewidth=1.2, elinewidth=0.6, capsize=0, drawstyle="steps-post", label=f"offline m = {m:,}")
    up.set_yticks([0.2, 0.5, 0.8, 0.9, 0.95, 0.98, 0.99])
    up.set_yticklabels(["0.2", "0.5", "0.8", "0.9", "0.95", "0.98", "0.99"])
    up.set_ylim(0.1, 0.995)
    up.set_xlim(0, p["n_transitions"])
    up.set_xlabel("steps")
    up.set_ylabel("accordance ratio")
    up.grid(True, alpha=0.3)
    up.legend(loc="lower right", fontsize=7, ncol=2, frameon=False)
    up.set_title(rf"$\epsilon_{{decay}} = 0$, $\chi = 0$, $\psi = {p['psi']:g}$; mean $\pm$ SEM over "
                 f"{p['n_mdps']} MDPs", fontsize=9)

    rho_vals = [float(r) for r in p["rhos"]]
    avg = summary["average_accordance"]
    mean = [avg["ogahc"][f"{r:g}"]["mean"] for r in p["rhos"]]
    sem = [avg["ogahc"][f"{r:g}"]["sem"] or 0.0 for r in p["rhos"]]
    h1 = low.errorbar(rho_vals, mean, yerr=sem, color="C0", marker="o", markersize=4, capsize=3,
                      label=r"OGAHC (bottom axis: $\rho$)")
    low.set_xlabel(r"$\rho$ (OGAHC)")
    low.set_ylabel("average accordance ratio")
    low.grid(True, alpha=0.3)
    top = low.twiny()
    m_vals = [float(m) for m in p["ms"]]
    mean = [avg["offline"][f"{m:g}"]["mean"] for m in p["ms"]]
    sem = [avg["offline"][f"{m:g}"]["sem"] or 0.0 for m in p["ms"]]
    h2 = top.errorbar(m_vals, mean, yerr=sem, color="C3", marker="s", markersize=3, capsize=2,
                      linestyle="--", label="offline (top axis: m)")
    top.set_xlabel("m (offline clustering)")
    top.set_xlim(0, p["n_transitions"])
    low.set_xlim(-0.5, max(rho_vals) + 0.5 if rho_vals else 1)
    low.legend(handles=[h1, h2], loc="lower center", fontsize=8, frameon=False)
    fig.tight_layout()
    return fig


# -- command line ------------------------------------------------------------------------------
def add_arguments(parser):
    add_runner_arguments(parser)
    parser.add_argument("--n-mdps", type=int, default=None, metavar="N",
                        help="number of random MDPs (default 50; 3 with --quick)")
    parser.add_argument("--n-transitions", type=int, default=None, metavar="N",
                        help=f"trajectory length, a multiple of {EVERY} (default 30000; 3000 with --quick)")
    return parser


def run(args):
    return online_experiment(n_mdps=args.n_mdps, seed=args.seed, quick=args.quick,
                             n_transitions=args.n_transitions, out=args.out, workers=args.workers,
                             scheduler=args.scheduler, progress=args.progress, resume=args.resume)
