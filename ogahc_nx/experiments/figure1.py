r"""Figure 1 (Section 4.1): which linkage criterion survives biased exploration and noise.

For each of ``n_mdps`` random cluster-grid MDPs (20 × 20 states, k = 7 clusters) a
trajectory of n = 25,000 ε-greedy transitions is sampled and clustered offline into
k = 7 clusters (Algorithm 1 stopped at ``n_clusters=7``) with three linkages:

* ``m_uniform`` — Mannor's M with uniform edge weights,
* ``ncut_on_policy`` — N̂cut with on-policy weights (Şimşek et al.),
* ``ncut_off_policy`` — N̂cut with off-policy weights (proposed),

and scored against the ground truth with the accordance ratio. Upper panel:
:math:`\epsilon_{decay} \in \{0, 10^{-5}, 10^{-4}, 10^{-3}, 10^{-2}\}` with
:math:`\chi = 0`; lower panel: :math:`\chi \in \{0, 0.05, 0.1, 0.2, 0.4, 0.8\}` with
:math:`\epsilon_{decay} = 0`. The point (χ = 0, ε_decay = 0) of both panels is the same
trajectory.

Conventions the paper leaves open (shared with :mod:`ogahc_nx.experiments.figure2`):
accordance is measured over all :math:`|S| = 400` states, and states the trajectory never
visited count as one extra cluster. As a diagnostic the CSV also holds
``accordance_visited``, the accordance over the visited states only, and ``adjusted_rand_index``, the chance-corrected agreement over all
states with the same conventions (the accordance ratio is unadjusted: every state alone
scores about 0.85 on these grids, one cluster about 0.15; both score 0 on the adjusted
index). MDP ``i`` of a seed is the same MDP here and in the
online experiment (the structure :math:`G_c` does not depend on χ).
"""
import time

import numpy as np

from ..validation import check_arguments
from ..metrics import accordance, adjusted_rand_index
from ..agglomerative import agglomerative_clustering
from ..envs import ClusterGridMDP, sample_trajectory
from ..sample_graph import transition_graph
from .runner import (
    add_runner_arguments,
    derive_seed,
    mean_sem,
    new_figure,
    run_tasks,
    task_seeds,
    task_store,
    ttest_pvalue,
    write_experiment_outputs,
)

__all__ = ["linkage_experiment", "plot_linkage", "CRITERIA", "EPSILON_DECAYS", "CHIS", "PAPER"]

DESCRIPTION = "Figure 1: linkage criteria (M, N-cut on-/off-policy) vs exploration and stochasticity"

#: (name, criterion, weights, label) of the three linkages compared.
CRITERIA = (
    ("m_uniform", "m", "uniform", "M (uniform)"),
    ("ncut_on_policy", "ncut", "on_policy", r"$\hat N_{cut}$ on-policy"),
    ("ncut_off_policy", "ncut", "off_policy", r"$\hat N_{cut}$ off-policy"),
)
EPSILON_DECAYS = (0.0, 1e-5, 1e-4, 1e-3, 1e-2)
CHIS = (0.0, 0.05, 0.1, 0.2, 0.4, 0.8)

#: The grid and cluster count of Section 4.
GRID_SIZE, N_CLUSTERS = 20, 7

#: What the paper states about Figure 1 (Section 4.1).
PAPER = {
    "epsilon_decay": "on-policy N-cut significantly worse than both other linkages for "
                     "epsilon_decay in {1e-5, 1e-4, 1e-3} (p < 0.008)",
    "chi": "M significantly worse than off-policy N-cut for 0.05 <= chi <= 0.8 (p < 0.0001)",
}

_QUICK = {"n_mdps": 3, "n_transitions": 5000}
_FULL = {"n_mdps": 50, "n_transitions": 25000}


# -- shared with the online experiment ---------------------------------------------------------
def cluster_grid_mdp(seq, chi=0.0):
    """MDP ``i`` of a sweep: its structure depends on the task's seed sequence alone."""
    return ClusterGridMDP(GRID_SIZE, N_CLUSTERS, chi, seed=derive_seed(seq, "mdp"))


def trajectory(mdp, seq, n, *, epsilon_decay=0.0):
    """The task's trajectory of ``n`` transitions for one (χ, ε_decay) condition (state indices)."""
    return sample_trajectory(mdp, n, epsilon_decay=epsilon_decay,
                             seed=derive_seed(seq, "trajectory", float(mdp.chi), float(epsilon_decay)))


def score(partition, truth, states):
    """Accordance over all ``states``; states missing from ``partition`` form one extra cluster."""
    return accordance(partition, truth, nodes=states, missing="cluster")


def score_adjusted(partition, truth, states):
    """:func:`score`'s conventions for the adjusted Rand index (0 = chance, 1 = the truth)."""
    return adjusted_rand_index(partition, truth, nodes=states, missing="cluster")


# -- the task ----------------------------------------------------------------------------------
def _conditions(epsilon_decays, chis):
    """(panel, epsilon_decay, chi) of every setting, upper panel first."""
    return ([("epsilon_decay", float(e), 0.0) for e in epsilon_decays]
            + [("chi", 0.0, float(c)) for c in chis])


def linkage_task(task):
    """All settings of one MDP: ``{"rows": [...], "seconds": float, "self_accordance": float}``."""
    index, seq, p = task["index"], task["seq"], task["params"]
    start = time.perf_counter()
    mdps, graphs, rows = {}, {}, []
    truth = None
    states = range(GRID_SIZE * GRID_SIZE)
    for panel, eps, chi in _conditions(p["epsilon_decays"], p["chis"]):
        if chi not in mdps:
            mdps[chi] = cluster_grid_mdp(seq, chi)
        mdp = mdps[chi]
        if truth is None:
            truth = [frozenset(mdp.encode_state(s) for s in c) for c in mdp.ground_truth]
        key = (eps, chi)
        if key not in graphs:
            T = trajectory(mdp, seq, p["n_transitions"], epsilon_decay=eps)
            graphs[key] = transition_graph(T, actions=range(mdp.n_actions))
        G = graphs[key]
        for name, criterion, weights, _ in CRITERIA:
            P = agglomerative_clustering(G, criterion=criterion, weights=weights, n_clusters=p["n_clusters"])
            rows.append({
                "mdp": index, "panel": panel, "criterion": name, "epsilon_decay": eps, "chi": chi,
                "accordance": score(P, truth, states),
                "accordance_visited": accordance(P, truth, nodes=G.nodes, missing="error"),
                "n_clusters": len(P),
                "n_visited": G.number_of_nodes(),
                "adjusted_rand_index": score_adjusted(P, truth, states),
            })
    return {"rows": rows, "seconds": time.perf_counter() - start,
            "self_accordance": score(truth, truth, states)}


# -- the experiment ----------------------------------------------------------------------------
def linkage_experiment(*, n_mdps=None, seed=0, quick=False, n_transitions=None, n_clusters=N_CLUSTERS,
                       epsilon_decays=EPSILON_DECAYS, chis=CHIS, out=None, workers=None, scheduler=None,
                       progress=True, resume=False):
    r"""Run the Figure 1 experiment; write ``linkage.csv``, ``linkage.json``, ``figure1.png``.

    Parameters
    ----------
    n_mdps : int, optional
        Number of random MDPs (default 50; 3 with ``quick``).
    seed : int, default 0
        Master seed; MDP ``i`` and its trajectories depend on ``(seed, i)`` only.
    quick : bool, default False
        A small run (3 MDPs, n = 5,000) for a first look and for tests.
    n_transitions : int, optional
        Trajectory length n (default 25,000; 5,000 with ``quick``).
    n_clusters : int, default 7
        k of the offline clustering.
    epsilon_decays, chis : sequences of float
        The x values of the upper and the lower panel.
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
        The summary written to ``linkage.json``: per panel, x value and criterion the
        mean accordance, its SEM and n; p-values of the paper's comparisons; the
        parameters, seed and version; ``"outputs"``.

    Raises
    ------
    ValueError
        If ``n_mdps`` or ``n_transitions`` is not a positive int.

    Examples
    --------
    A tiny sweep (2 MDPs, 500 transitions, two x values per panel), in memory:

    >>> from ogahc_nx.experiments.figure1 import linkage_experiment
    >>> s = linkage_experiment(n_mdps=2, n_transitions=500, epsilon_decays=(0.0, 1e-3),
    ...                        chis=(0.0, 0.2), workers=1, progress=False)
    >>> [e["x"] for e in s["panels"]["chi"]]
    [0.0, 0.2]
    >>> acc = s["panels"]["epsilon_decay"][1]["accordance"]
    >>> sorted(acc)
    ['m_uniform', 'ncut_off_policy', 'ncut_on_policy']
    >>> acc["ncut_off_policy"]["n"], round(acc["ncut_off_policy"]["mean"], 2)
    (2, 0.59)
    >>> linkage_experiment(n_mdps=0)
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: n_mdps must be a positive int, got 0
    """
    defaults = _QUICK if quick else _FULL
    n_mdps = defaults["n_mdps"] if n_mdps is None else n_mdps
    n_transitions = defaults["n_transitions"] if n_transitions is None else n_transitions
    n_mdps, n_transitions = check_arguments("linkage_experiment", n_mdps=n_mdps,
                                            n_transitions=n_transitions).values()
    params = {
        "n_mdps": n_mdps, "n_transitions": n_transitions, "n_clusters": n_clusters,
        "grid_size": GRID_SIZE, "mdp_clusters": N_CLUSTERS,
        "epsilon_decays": [float(e) for e in epsilon_decays], "chis": [float(c) for c in chis],
        "criteria": [c[0] for c in CRITERIA], "quick": bool(quick),
        "scoring": "accordance over all 400 states; unvisited states form one extra cluster",
    }
    tasks = [{"index": i, "seq": s, "params": params} for i, s in enumerate(task_seeds(seed, n_mdps))]
    start = time.perf_counter()
    results = run_tasks(linkage_task, tasks, workers=workers, scheduler=scheduler, progress=progress,
                        desc="Figure 1 (MDPs)",
                        store=task_store(out, "linkage", params, seed, resume=resume))
    wall = time.perf_counter() - start
    rows = [r for res in results for r in res["rows"]]
    summary = summarize_linkage(rows, params)
    summary["checks"] = {"ground_truth_self_accordance": min(res["self_accordance"] for res in results)}
    summary["timing"] = {"wall_seconds": wall, "task_seconds_total": sum(res["seconds"] for res in results),
                         "workers": workers, "scheduler": scheduler}
    if out is not None:
        write_experiment_outputs(out, "linkage", summary, tables=[("linkage.csv", rows)],
                      figures=[("figure1.png", plot_linkage(summary))], seed=seed)
    summary["seed"] = seed
    return summary


def summarize_linkage(rows, params):
    """Means ± SEM per panel, x value and criterion; p-values of the paper's comparisons."""
    values = _by_setting(rows, "accordance")
    visited = _by_setting(rows, "accordance_visited")
    adjusted = _by_setting(rows, "adjusted_rand_index")
    panels = {}
    for panel, xs in (("epsilon_decay", params["epsilon_decays"]), ("chi", params["chis"])):
        entries = []
        for x in xs:
            acc = {name: values[(panel, x, name)] for name, *_ in CRITERIA}
            vis = {name: visited[(panel, x, name)] for name, *_ in CRITERIA}
            entry = {"x": x, "accordance": {name: mean_sem(v) for name, v in acc.items()},
                     "accordance_visited": {name: mean_sem(v) for name, v in vis.items()},
                     "adjusted_rand_index": {name: mean_sem(adjusted[(panel, x, name)])
                                             for name, *_ in CRITERIA},
                     "p_values_visited": {
                         "ncut_on_policy_vs_ncut_off_policy": ttest_pvalue(vis["ncut_on_policy"], vis["ncut_off_policy"]),
                         "m_uniform_vs_ncut_off_policy": ttest_pvalue(vis["m_uniform"], vis["ncut_off_policy"]),
                     }}
            if panel == "epsilon_decay":
                entry["p_values"] = {
                    "ncut_on_policy_vs_ncut_off_policy": ttest_pvalue(acc["ncut_on_policy"], acc["ncut_off_policy"]),
                    "ncut_on_policy_vs_m_uniform": ttest_pvalue(acc["ncut_on_policy"], acc["m_uniform"]),
                }
            else:
                entry["p_values"] = {
                    "m_uniform_vs_ncut_off_policy": ttest_pvalue(acc["m_uniform"], acc["ncut_off_policy"]),
                    "ncut_on_policy_vs_ncut_off_policy": ttest_pvalue(acc["ncut_on_policy"], acc["ncut_off_policy"]),
                }
            entries.append(entry)
        panels[panel] = entries
    return {"experiment": "linkage", "figure": 1, "parameters": params, "panels": panels,
            "claims": _check_claims(panels), "paper": PAPER}


def _by_setting(rows, column):
    """``{(panel, x, criterion): [value of column per MDP, in MDP order]}``."""
    by = {}
    for r in rows:
        x = r["epsilon_decay"] if r["panel"] == "epsilon_decay" else r["chi"]
        by.setdefault((r["panel"], x, r["criterion"]), []).append((r["mdp"], r[column]))
    return {k: [a for _, a in sorted(v)] for k, v in by.items()}


def _check_claims(panels):
    """The paper's two statements, evaluated on our numbers."""
    def worse(entry, a, b, key, alpha):
        acc, p = entry["accordance"], entry["p_values"][key]
        return bool(p is not None and p < alpha and acc[a]["mean"] < acc[b]["mean"])

    upper = [e for e in panels["epsilon_decay"] if e["x"] in (1e-5, 1e-4, 1e-3)]
    lower = [e for e in panels["chi"] if 0.05 <= e["x"] <= 0.8]
    return {
        "ncut_on_policy_worse_for_intermediate_epsilon_decay": {
            str(e["x"]): {
                "vs_ncut_off_policy": worse(e, "ncut_on_policy", "ncut_off_policy", "ncut_on_policy_vs_ncut_off_policy", 0.008),
                "vs_m_uniform": worse(e, "ncut_on_policy", "m_uniform", "ncut_on_policy_vs_m_uniform", 0.008),
            } for e in upper
        },
        "m_uniform_worse_than_ncut_off_policy_for_chi_0.05_to_0.8": {
            str(e["x"]): worse(e, "m_uniform", "ncut_off_policy", "m_uniform_vs_ncut_off_policy", 0.0001)
            for e in lower
        },
    }


# -- the figure --------------------------------------------------------------------------------
_STYLE = {"m_uniform": dict(color="C0", marker="o"),
          "ncut_on_policy": dict(color="C3", marker="s"),
          "ncut_off_policy": dict(color="C2", marker="^")}


def plot_linkage(summary):
    """Figure 1 from a summary: accordance vs ε_decay (upper) and vs χ (lower), SEM error bars.

    Parameters
    ----------
    summary : dict
        A summary of :func:`linkage_experiment` (or read back from ``linkage.json``).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, one line per linkage criterion, mean ± SEM over the MDPs.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from ogahc_nx.experiments.figure1 import linkage_experiment, plot_linkage
    >>> s = linkage_experiment(n_mdps=2, n_transitions=500, epsilon_decays=(0.0, 1e-3),
    ...                        chis=(0.0, 0.2), workers=1, progress=False)
    >>> fig = plot_linkage(s)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['accordance ratio', 'accordance ratio']
    >>> [len(ax.get_legend().get_texts()) for ax in fig.axes]  # three criteria per panel
    [3, 3]
    >>> plt.close(fig)
    """
    n = summary["parameters"]["n_mdps"]
    fig, (up, low) = new_figure(2, 1, figsize=(6.0, 7.0))
    for ax, panel in ((up, "epsilon_decay"), (low, "chi")):
        entries = summary["panels"][panel]
        xs = [e["x"] for e in entries]
        pos = np.arange(len(xs), dtype=float)  # categorical axes, as both grids are uneven
        if panel == "epsilon_decay":
            ax.set_xticks(pos, [_decay_label(x) for x in xs])
            ax.set_xlabel(r"$\epsilon_{decay}$")
        else:
            ax.set_xticks(pos, [f"{x:g}" for x in xs])
            ax.set_xlabel(r"$\chi$")
        shift = 0.06
        for j, (name, *_, label) in enumerate(CRITERIA):
            mean = [e["accordance"][name]["mean"] for e in entries]
            sem = [e["accordance"][name]["sem"] or 0.0 for e in entries]
            ax.errorbar(pos + (j - 1) * shift, mean, yerr=sem, capsize=3, linewidth=1.2, markersize=5,
                        label=label, **_STYLE[name])
        ax.set_ylabel("accordance ratio")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8, frameon=False)
    n_tr = f"{summary['parameters']['n_transitions']:,}"
    k = summary["parameters"]["n_clusters"]
    up.set_title(rf"$\chi = 0$, n = {n_tr}, k = {k}; mean $\pm$ SEM over {n} MDPs", fontsize=9)
    low.set_title(rf"$\epsilon_{{decay}} = 0$, n = {n_tr}, k = {k}; mean $\pm$ SEM over {n} MDPs", fontsize=9)
    fig.tight_layout()
    return fig


def _decay_label(x):
    if x == 0:
        return "0"
    exp = int(round(np.log10(x)))
    return rf"$10^{{{exp}}}$" if np.isclose(x, 10.0**exp) else f"{x:g}"


# -- command line ------------------------------------------------------------------------------
def add_arguments(parser):
    add_runner_arguments(parser)
    parser.add_argument("--n-mdps", type=int, default=None, metavar="N",
                        help="number of random MDPs (default 50; 3 with --quick)")
    parser.add_argument("--n-transitions", type=int, default=None, metavar="N",
                        help="trajectory length (default 25000; 5000 with --quick)")
    return parser


def run(args):
    return linkage_experiment(n_mdps=args.n_mdps, seed=args.seed, quick=args.quick,
                              n_transitions=args.n_transitions, out=args.out, workers=args.workers,
                              scheduler=args.scheduler, progress=args.progress, resume=args.resume)
