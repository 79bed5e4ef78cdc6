r"""Figure 4 (Section 5): skill discovery strategies in the multi-task four-room maze.

The two-level agent of :mod:`ogahc_nx.agents` learns the 12 tasks of the 23 × 23
four-room maze (:class:`~ogahc_nx.envs.FourRoomMaze`; one task, drawn at random, per
episode) with the skills of one discovery strategy:

* ``none`` — no skills, the prototype option only (lower baseline);
* ``predefined`` — the skill prototypes of the ground-truth rooms from the start
  (upper baseline);
* ``ogahc`` — OGAHC (Algorithm 2), :math:`\rho \in \{0, 1, 2, 4, 6, 10, 15, 20, 30\}`;
* ``lgp`` — Local Graph Partitioning (Şimşek et al. 2005),
  :math:`t_o \in \{1, 2, 5, 10, 15, 20, 30\}`;
* ``offline`` — one offline clustering (Mannor et al. 2004) after ``m`` steps without a
  novel state, :math:`m \in \{5000, 10000, 20000, 30000, 40000, 50000\}`.

Every setting is run 15 times for 1,000 episodes with the paper's agent settings
(:math:`\gamma = 0.99`, :math:`\alpha = 1`, :math:`\beta = 0.01`, optimistic values 0,
:math:`r_p = -100`, :math:`|\psi| = 0.075`; LGP :math:`t_p = 0.2`, :math:`l_o = 20`,
:math:`h = 1000`, update frequency 250). The score of a run is its average reward per
episode over all episodes; a setting reports the mean and standard error of that score
over its runs. ``slip`` (``--slip P``) makes the maze's moves random: with probability P a
move goes in a uniformly random one of the four directions (a hypothesis for the
paper's reward scale, see REPRODUCTION.md; the paper does not say its maze is
stochastic).

One task of the runner is one (setting, run) pair. Its agent seed is
``derive_seed(task_seeds(seed, runs)[run], "agent", strategy, value)``: it depends on the
master seed, the run index and the setting alone, so the numbers do not depend on the
workers, on the order of the tasks or on which other settings are in the sweep, and runs
of different settings are independent (as Student's t-test assumes).

Outputs (in ``--out``):

* ``multitask_runs.csv`` — one row per setting × run: the run's average reward, steps,
  final number of skills, the episode in which the first skill appeared and the one by
  whose end the final number of skills was reached, and its run time;
* ``multitask_episodes.csv`` — one row per setting × run × episode: task, reward,
  length and number of skills at the end of the episode (the raw learning curves);
* ``multitask.json`` — the summary: mean ± SEM per setting, the share of the possible
  gain (predefined − none) each setting realises, the paper's comparisons as
  t-test p-values, the claims evaluated on our numbers, timing;
* ``figure4.png`` — average reward per episode against the parameter value (ρ and
  :math:`t_o` on the bottom axis, m on the top axis) with SEM error bars and bands for
  the two baselines; ``figure4_curves.png`` — learning curves (moving average and
  running average of the reward per episode) and the number of skills over the first
  episodes.

``--replot`` makes the summary and the figures again from the two CSV tables alone.
"""
import time
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..validation import check_arguments
from .._engine import numba_available
from .figure4_plots import plot_figure4, plot_learning_curves, plot_slip_sensitivity
from .figure4_settings import MS, PAPER, PARAMETER, RHOS, T_OS, setting_label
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

__all__ = [
    "multitask_experiment",
    "multitask_task",
    "summarize_multitask",
    "load_results",
    "plot_figure4",
    "plot_learning_curves",
    "plot_slip_sensitivity",
    "settings",
    "RHOS",
    "T_OS",
    "MS",
    "PAPER",
]

DESCRIPTION = "Figure 4: reward per episode of OGAHC, LGP, offline clustering, predefined and no skills"

_FULL = {"runs": 15, "episodes": 1000, "rhos": RHOS, "t_os": T_OS, "ms": MS}
_QUICK = {"runs": 3, "episodes": 40, "rhos": (0, 10), "t_os": (10,), "ms": (5000,)}

_STRATEGY_ORDER = ("none", "predefined", "ogahc", "offline", "lgp")


def settings(rhos=RHOS, t_os=T_OS, ms=MS):
    """The (strategy, value) pairs of a sweep: the baselines, then OGAHC, offline and LGP.

    Examples
    --------
    >>> from ogahc_nx.experiments.figure4 import settings
    >>> settings(rhos=(10,), t_os=(5,), ms=(30000,))
    [('none', None), ('predefined', None), ('ogahc', 10), ('offline', 30000), ('lgp', 5)]
    """
    return ([("none", None), ("predefined", None)]
            + [("ogahc", _number(r)) for r in rhos]
            + [("offline", int(m)) for m in ms]
            + [("lgp", int(t)) for t in t_os])


def _number(x):
    x = float(x)
    return int(x) if x.is_integer() else x


# -- the task ----------------------------------------------------------------------------------
def multitask_task(task):
    """One run of one setting: per-episode arrays and the run's statistics.

    The runner's task function of :func:`multitask_experiment` (a top-level function, so
    that it can run in another process).

    Parameters
    ----------
    task : dict
        ``{"strategy", "value", "run", "seq", "episodes"}`` and optionally ``"slip"``
        (of the maze, default 0) and ``"params"`` (further keyword arguments of the
        strategy, e.g. ``{"terminal_skills": False}``): the discovery strategy (see
        :data:`PARAMETER`), the value of its varied parameter (None for the baselines),
        the run index, the run's seed sequence (``task_seeds(seed, runs)[run]``) and the
        number of episodes. The agent's seed depends on the strategy and the value
        only, so runs that differ in ``params`` are paired.

    Returns
    -------
    dict
        ``rewards``, ``lengths``, ``tasks``, ``n_skills``: per-episode NumPy arrays (the
        reward, the number of primitive steps, the task index, the number of skills at
        the end of the episode); ``row``: the run's row of ``multitask_runs.csv``.

    Examples
    --------
    Three episodes of the agent with the predefined skills (8 skills from the start):

    >>> from ogahc_nx.experiments import task_seeds
    >>> from ogahc_nx.experiments.figure4 import multitask_task
    >>> seq = task_seeds(0, 1)[0]
    >>> r = multitask_task({"strategy": "predefined", "value": None, "run": 0, "seq": seq, "episodes": 3})
    >>> r["lengths"].tolist(), r["n_skills"].tolist()
    ([3566, 365, 683], [8, 8, 8])
    >>> r["row"]["mean_reward"], r["row"]["total_steps"], r["row"]["first_skill_episode"]
    (-1538.0, 4614, 0)
    """
    from ..agents import run_multitask
    from ..envs import FourRoomMaze

    strategy, value, run, seq = task["strategy"], task["value"], task["run"], task["seq"]
    name = PARAMETER[strategy]
    params = {} if name is None else {name: value}
    params.update(task.get("params", {}))
    if strategy == "ogahc" and numba_available():
        # hundreds of re-clusterings per run: the compiled kernel pays for its loading
        # even on the maze's few hundred states (the same skills, bit for bit)
        params["engine"] = "numba"
    agent_seed = derive_seed(seq, "agent", strategy, value)
    start = time.perf_counter()
    env = FourRoomMaze(slip=task.get("slip", 0.0))
    result = run_multitask(strategy, params, seed=agent_seed, n_episodes=task["episodes"], env=env)
    seconds = time.perf_counter() - start
    lengths = result["episode_lengths"]
    n_skills = result["n_skills"]
    first_step = next((step for step, n in result["skill_events"] if n > 0), None)
    row = {
        "strategy": strategy, "parameter": name or "", "value": value, "run": run, "seed": agent_seed,
        "mean_reward": result["mean_reward"], "total_steps": result["total_steps"],
        "n_skills": int(n_skills[-1]),
        "first_skill_step": first_step,
        "first_skill_episode": _episode_of(first_step, lengths),
        "final_skills_episode": _final_skills_episode(n_skills),
        "truncated": result["truncated"], "seconds": seconds,
    }
    return {"row": row, "rewards": result["episode_rewards"], "lengths": lengths,
            "tasks": result["tasks"], "n_skills": n_skills}


def _episode_of(step, lengths):
    """The episode (from 1) whose steps include ``step`` (from 1); 0 for step 0, None for None."""
    if step is None:
        return None
    if step == 0:
        return 0
    return int(np.searchsorted(np.cumsum(lengths), step)) + 1


def _final_skills_episode(n_skills):
    """The first episode (from 1) by whose end the run had its final number of skills (None: no skills)."""
    final = int(n_skills[-1])
    if final == 0:
        return None
    below = np.flatnonzero(n_skills != final)
    return 1 if below.size == 0 else int(below[-1]) + 2


# -- the experiment ----------------------------------------------------------------------------
def multitask_experiment(*, runs=None, episodes=None, seed=0, quick=False, rhos=None, t_os=None, ms=None,
                         slip=0.0, out=None, workers=None, scheduler=None, progress=True, replot=False,
                         resume=False):
    r"""Run the Figure 4 experiment; write its CSV tables, JSON summary and figures.

    Parameters
    ----------
    runs : int, optional
        Independent runs per setting (default 15; 3 with ``quick``).
    episodes : int, optional
        Episodes per run (default 1000; 40 with ``quick``).
    seed : int, default 0
        Master seed; run ``i`` of a setting depends on ``(seed, i, setting)`` only.
    quick : bool, default False
        A small run (ρ ∈ {0, 10}, :math:`t_o` = 10, m = 5000; 3 runs × 40 episodes) for a
        first look and for tests.
    rhos, t_os, ms : sequences of numbers, optional
        The parameter grids of OGAHC, LGP and offline clustering (default Figure 4's;
        an empty sequence leaves the strategy out).
    slip : float, default 0.0
        Probability that a move of the maze goes in a uniformly random direction
        (:class:`~ogahc_nx.envs.FourRoomMaze`); the paper's maze is deterministic as far
        as it says. Run ``i`` of a setting uses the same agent seed for every slip.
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
    replot : bool, default False
        Run nothing: make the summary and the figures again from the CSV tables in
        ``out`` (see :func:`load_results`); the other arguments but ``out`` are ignored.

    Returns
    -------
    dict
        The summary written to ``multitask.json`` (see :func:`summarize_multitask`), with
        ``"timing"``, ``"seed"`` and ``"outputs"``.

    Examples
    --------
    >>> from ogahc_nx.experiments.figure4 import multitask_experiment
    >>> s = multitask_experiment(runs=2, episodes=10, rhos=(), t_os=(), ms=(), workers=1, progress=False)
    >>> [e["label"] for e in s["settings"]]
    ['none', 'predefined']
    >>> s["settings"][1]["reward"]["mean"] > s["settings"][0]["reward"]["mean"]
    True
    """
    if replot:
        if out is None:
            raise ParameterError("replot needs out, the directory of a finished sweep")
        return _replot(out, seed)
    defaults = _QUICK if quick else _FULL
    runs = defaults["runs"] if runs is None else runs
    episodes = defaults["episodes"] if episodes is None else episodes
    runs, episodes = check_arguments("multitask_experiment", runs=runs, episodes=episodes).values()
    grid = {k: tuple(defaults[k] if v is None else v) for k, v in (("rhos", rhos), ("t_os", t_os), ("ms", ms))}
    for name, values in grid.items():
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= (0 if name == "rhos" else 1):
                raise ParameterError(f"{name} must hold numbers >= {0 if name == 'rhos' else 1}, got {v!r}",
                                     name)
    slip = check_arguments("multitask_experiment", slip=slip)["slip"]
    sweep = settings(**grid)
    params = {
        "runs": runs, "episodes": episodes, "quick": bool(quick),
        "rhos": [_number(r) for r in grid["rhos"]], "t_os": [int(t) for t in grid["t_os"]],
        "ms": [int(m) for m in grid["ms"]],
        "agent": {"gamma": 0.99, "alpha": 1.0, "beta": 0.01, "q_init": 0.0, "r_p": -100.0,
                  "option_init": "prototype"},
        "ogahc": {"psi": -0.075, "criterion": "ncut", "every": 500},
        "offline": {"criterion": "m", "psi": 50.0},
        "lgp": {"t_p": 0.2, "psi": 0.075, "l_o": 20, "h": 1000, "update_frequency": 250,
                "t_o": "minimum visits", "initiation_set": "L-Cut, fixed at creation"},
        "maze": "packaged 23 x 23 four-room maze, 12 tasks",
        "slip": slip,
        "score": "average reward per episode over all episodes of a run",
    }
    seqs = task_seeds(seed, runs)
    tasks = [{"strategy": s, "value": v, "run": i, "seq": seqs[i], "episodes": episodes, "slip": slip}
             for s, v in sweep for i in range(runs)]
    start = time.perf_counter()
    results = run_tasks(multitask_task, tasks, workers=workers, scheduler=scheduler, progress=progress,
                        desc="Figure 4 (runs)",
                        store=task_store(out, "multitask", params, seed, resume=resume))
    wall = time.perf_counter() - start
    summary = summarize_multitask(results, params)
    summary["timing"] = {"wall_seconds": wall,
                         "task_seconds_total": sum(r["row"]["seconds"] for r in results),
                         "task_seconds_by_strategy": _seconds_by_strategy(results),
                         "workers": workers, "scheduler": scheduler}
    if out is not None:
        write_experiment_outputs(out, "multitask", summary,
                      tables=[("multitask_runs.csv", [r["row"] for r in results]),
                              ("multitask_episodes.csv", _episode_rows(results))],
                      figures=_figures(summary), seed=seed)
    summary["seed"] = seed
    return summary


def _figures(summary):
    return [("figure4.png", plot_figure4(summary)), ("figure4_curves.png", plot_learning_curves(summary))]


def load_results(out):
    """The results of a finished sweep, read back from ``multitask_runs.csv`` and ``multitask_episodes.csv``.

    Returns the list :func:`multitask_experiment` summarises (one dict per setting × run,
    with ``row`` and the per-episode arrays), so that a summary and its figures can be
    made again from the tables alone (``--replot``).

    Parameters
    ----------
    out : path-like
        The output directory of the sweep.

    Returns
    -------
    list of dict
        As :func:`multitask_task` returns them, in the row order of
        ``multitask_runs.csv``: ``row`` with its numbers parsed (empty cells are None),
        and ``rewards``, ``lengths``, ``tasks``, ``n_skills`` as NumPy arrays in episode
        order.

    Raises
    ------
    FileNotFoundError
        If one of the two tables is missing.
    KeyError
        If a row of ``multitask_episodes.csv`` belongs to no run of ``multitask_runs.csv``.
    ValueError
        If a number cannot be parsed.

    Examples
    --------
    A sweep of one run of two episodes, its tables written by hand:

    >>> import tempfile
    >>> from pathlib import Path
    >>> from ogahc_nx.experiments.figure4 import load_results
    >>> with tempfile.TemporaryDirectory() as out:
    ...     _ = (Path(out) / "multitask_runs.csv").write_text(
    ...         "strategy,parameter,value,run,seed,mean_reward,total_steps,n_skills,first_skill_step,"
    ...         "first_skill_episode,final_skills_episode,truncated,seconds\\n"
    ...         "ogahc,rho,10,0,7,-350.5,701,3,120,1,2,0,0.5\\n")
    ...     _ = (Path(out) / "multitask_episodes.csv").write_text(
    ...         "strategy,parameter,value,run,episode,task,reward,length,n_skills\\n"
    ...         "ogahc,rho,10,0,2,9,-201.0,201,3\\n"
    ...         "ogahc,rho,10,0,1,4,-500.0,500,1\\n")
    ...     [r] = load_results(out)
    >>> r["row"]["value"], r["row"]["first_skill_step"], r["row"]["mean_reward"]
    (10, 120, -350.5)
    >>> r["rewards"].tolist(), r["tasks"].tolist(), r["n_skills"].tolist()
    ([-500.0, -201.0], [4, 9], [1, 3])
    """
    import csv

    out = Path(out)
    with open(out / "multitask_runs.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    ints = ("run", "seed", "total_steps", "n_skills", "first_skill_step", "first_skill_episode",
            "final_skills_episode", "truncated")
    results, index = [], {}
    for row in rows:
        row = dict(row)
        for k in ints:
            row[k] = None if row[k] == "" else int(row[k])
        for k in ("mean_reward", "seconds"):
            row[k] = float(row[k])
        row["value"] = None if row["value"] == "" else _number(row["value"])
        index[(row["strategy"], row["value"], row["run"])] = len(results)
        results.append({"row": row, "episodes": []})
    with open(out / "multitask_episodes.csv", newline="", encoding="utf-8") as f:
        for e in csv.DictReader(f):
            value = None if e["value"] == "" else _number(e["value"])
            results[index[(e["strategy"], value, int(e["run"]))]]["episodes"].append(
                (int(e["episode"]), int(e["task"]), float(e["reward"]), int(e["length"]), int(e["n_skills"])))
    for r in results:
        ep = sorted(r.pop("episodes"))
        r["tasks"] = np.array([x[1] for x in ep], dtype=np.int64)
        r["rewards"] = np.array([x[2] for x in ep], dtype=np.float64)
        r["lengths"] = np.array([x[3] for x in ep], dtype=np.int64)
        r["n_skills"] = np.array([x[4] for x in ep], dtype=np.int64)
    return results


def _replot(out, seed):
    """Summary and figures again from the CSVs of ``out`` (timing kept from its old summary)."""
    import json

    out = Path(out)
    old = {}
    if (out / "multitask.json").exists():
        with open(out / "multitask.json", encoding="utf-8") as f:
            old = json.load(f)
    results = load_results(out)
    if not results:
        raise ParameterError(f"{out / 'multitask_runs.csv'} has no runs")
    runs = 1 + max(r["row"]["run"] for r in results)
    episodes = int(results[0]["rewards"].size)
    params = dict(old.get("parameters") or {})
    params.update({"runs": runs, "episodes": episodes})
    for key, strategy in (("rhos", "ogahc"), ("t_os", "lgp"), ("ms", "offline")):
        params[key] = sorted({r["row"]["value"] for r in results if r["row"]["strategy"] == strategy})
    summary = summarize_multitask(results, params)
    if "timing" in old:
        summary["timing"] = old["timing"]
    return write_experiment_outputs(out, "multitask", summary, kept=["multitask_runs.csv", "multitask_episodes.csv"],
                         figures=_figures(summary), seed=old.get("seed", seed))


def _seconds_by_strategy(results):
    out = {}
    for r in results:
        out[r["row"]["strategy"]] = out.get(r["row"]["strategy"], 0.0) + r["row"]["seconds"]
    return out


def _episode_rows(results):
    rows = []
    for r in results:
        head = r["row"]
        strategy, name, value, run = head["strategy"], head["parameter"], head["value"], head["run"]
        for e, (task, reward, length, k) in enumerate(zip(r["tasks"].tolist(), r["rewards"].tolist(),
                                                          r["lengths"].tolist(), r["n_skills"].tolist()), 1):
            rows.append({"strategy": strategy, "parameter": name, "value": value, "run": run, "episode": e,
                         "task": task, "reward": reward, "length": length, "n_skills": k})
    return rows


# -- the summary -------------------------------------------------------------------------------
def summarize_multitask(results, params, *, window=25, early=50):
    """Mean ± SEM per setting, the paper's comparisons, learning curves.

    Parameters
    ----------
    results : list of dict
        Results of :func:`multitask_task`.
    params : dict
        The run's parameters (stored in the summary); ``params["rhos"]`` (the OGAHC
        grid) names the comparisons with OGAHC. The figures also read ``"runs"``,
        ``"episodes"``, ``"t_os"``, ``"ms"`` and (optionally) ``"slip"``.
    window : int, default 25
        Width of the moving average of the learning curves.
    early : int, default 50
        Episodes of the skill-count curves.

    Returns
    -------
    dict
        ``"settings"``: per setting its ``strategy``, ``value``, ``label``, ``reward``
        (mean, sem, n of the runs' average rewards), ``gain_share`` (share of the
        predefined − none gain), ``first_skill_episode`` and ``final_skills_episode``
        (median and mean over the runs), ``n_skills`` (mean final count);
        ``"best"``: best value per strategy; ``"comparisons"``: t-test p-values;
        ``"claims"``: the paper's statements on our numbers; ``"curves"``: per setting
        the moving-average reward curve and the mean skill count of the first episodes.

    Raises
    ------
    KeyError
        If ``params`` lacks ``"rhos"``.

    Examples
    --------
    Two runs of three episodes of each baseline:

    >>> from ogahc_nx.experiments import task_seeds
    >>> from ogahc_nx.experiments.figure4 import multitask_task, summarize_multitask
    >>> seqs = task_seeds(0, 2)
    >>> results = [multitask_task({"strategy": s, "value": None, "run": i, "seq": seqs[i], "episodes": 3})
    ...            for s in ("none", "predefined") for i in range(2)]
    >>> params = {"runs": 2, "episodes": 3, "rhos": [], "t_os": [], "ms": []}
    >>> summary = summarize_multitask(results, params)
    >>> [(e["label"], e["reward"]["n"]) for e in summary["settings"]]
    [('none', 2), ('predefined', 2)]
    >>> {e["label"]: e["gain_share"] for e in summary["settings"]} == {"none": 0.0, "predefined": 1.0}
    True
    >>> sorted(summary["comparisons"])
    ['predefined_vs_none']
    """
    groups = {}
    for r in results:
        key = (r["row"]["strategy"], r["row"]["value"])
        groups.setdefault(key, []).append(r)
    for g in groups.values():
        g.sort(key=lambda r: r["row"]["run"])
    scores = {k: [r["row"]["mean_reward"] for r in g] for k, g in groups.items()}
    base = {s: mean_sem(scores[(s, None)])["mean"] for s in ("none", "predefined") if (s, None) in scores}
    gain = base["predefined"] - base["none"] if len(base) == 2 else None

    entries = []
    for key, g in groups.items():
        strategy, value = key
        stat = mean_sem(scores[key])
        first = [r["row"]["first_skill_episode"] for r in g if r["row"]["first_skill_episode"] is not None]
        final = [r["row"]["final_skills_episode"] for r in g if r["row"]["final_skills_episode"] is not None]
        entries.append({
            "strategy": strategy, "parameter": PARAMETER[strategy], "value": value,
            "label": setting_label(strategy, value), "reward": stat,
            "gain_share": None if not gain else (stat["mean"] - base["none"]) / gain,
            "first_skill_episode": _median_mean(first, len(g)),
            "final_skills_episode": _median_mean(final, len(g)),
            "n_skills": float(np.mean([r["row"]["n_skills"] for r in g])),
            "seconds": float(np.mean([r["row"]["seconds"] for r in g])),
        })
    best = {}
    for e in entries:
        s = e["strategy"]
        if PARAMETER[s] is not None and (s not in best or e["reward"]["mean"] > best[s]["reward"]["mean"]):
            best[s] = e
    comparisons = _comparisons(scores, best, params)
    summary = {
        "experiment": "multitask", "figure": 4, "parameters": params, "settings": entries,
        "best": {s: {"value": e["value"], "reward": e["reward"]} for s, e in best.items()},
        "comparisons": comparisons,
        "claims": _claims(entries, best, comparisons, base),
        "curves": _curves(groups, window, early),
        "paper": PAPER,
    }
    return summary


def _median_mean(values, n_runs):
    if not values:
        return {"median": None, "mean": None, "runs_with_skills": 0, "runs": n_runs}
    return {"median": float(np.median(values)), "mean": float(np.mean(values)),
            "runs_with_skills": len(values), "runs": n_runs}


def _comparisons(scores, best, params):
    """p-values (Student's t-test) of the comparisons the paper makes."""
    out = {}

    def add(name, a, b):
        if a in scores and b in scores:
            out[name] = {"a": setting_label(*a), "b": setting_label(*b), "p_value": ttest_pvalue(scores[a], scores[b])}

    add("predefined_vs_none", ("predefined", None), ("none", None))
    for rho in params["rhos"]:
        add(f"ogahc_rho={rho}_vs_predefined", ("ogahc", rho), ("predefined", None))
    for s in ("ogahc", "offline", "lgp"):
        if s in best:
            add(f"best_{s}_vs_predefined", (s, best[s]["value"]), ("predefined", None))
            add(f"best_{s}_vs_none", (s, best[s]["value"]), ("none", None))
    if "offline" in best:
        for rho in params["rhos"]:
            add(f"ogahc_rho={rho}_vs_best_offline", ("ogahc", rho), ("offline", best["offline"]["value"]))
    if "offline" in best and "lgp" in best:
        add("best_offline_vs_best_lgp", ("offline", best["offline"]["value"]), ("lgp", best["lgp"]["value"]))
    return out


def _claims(entries, best, comparisons, base, alpha=0.05):
    """The paper's statements, evaluated on our numbers (relative to our own baselines)."""
    def mean(s, v):
        return next((e["reward"]["mean"] for e in entries if e["strategy"] == s and e["value"] == v), None)

    def share(s, v):
        return next((e["gain_share"] for e in entries if e["strategy"] == s and e["value"] == v), None)

    claims = {}
    if len(base) == 2:
        claims["predefined_beats_none"] = base["predefined"] > base["none"]
    order = [("predefined", base.get("predefined"))]
    for s in ("ogahc", "offline", "lgp"):
        if s in best:
            order.append((f"best {s}", best[s]["reward"]["mean"]))
    order.append(("none", base.get("none")))
    order = [(k, v) for k, v in order if v is not None]
    claims["ranking"] = [k for k, _ in sorted(order, key=lambda kv: -kv[1])]
    if {"ogahc", "offline", "lgp"} <= set(best) and len(base) == 2:
        b = {s: best[s]["reward"]["mean"] for s in best}
        claims["ordering_ogahc_offline_lgp_none"] = bool(b["ogahc"] > b["offline"] > b["lgp"] > base["none"])
    ogahc = [e for e in entries if e["strategy"] == "ogahc"]
    if ogahc and len(base) == 2:
        claims["ogahc_gain_share_min_for_rho_le_15"] = min(
            (e["gain_share"] for e in ogahc if e["value"] <= 15), default=None)
        claims["ogahc_not_significantly_below_predefined"] = {
            str(e["value"]): not (e["reward"]["mean"] < base["predefined"]
                                  and (comparisons.get(f"ogahc_rho={e['value']}_vs_predefined", {}).get("p_value")
                                       or 1.0) < alpha)
            for e in ogahc}
        if "offline" in best:
            claims["ogahc_above_best_offline"] = {str(e["value"]): e["reward"]["mean"] > best["offline"]["reward"]["mean"]
                                                  for e in ogahc}
    if "lgp" in best and len(base) == 2:
        claims["lgp_best_gain_share"] = share("lgp", best["lgp"]["value"])
    if "offline" in best and len(base) == 2:
        claims["offline_best_m"] = best["offline"]["value"]
        claims["offline_best_gain_share"] = share("offline", best["offline"]["value"])
    if mean("ogahc", 10) is not None and len(base) == 2:
        claims["ogahc_rho_10_gain_share"] = share("ogahc", 10)
    claims["alpha"] = alpha
    return claims


def _moving_average(x, window):
    x = np.asarray(x, dtype=float)
    w = max(1, min(int(window), x.size))
    c = np.concatenate([[0.0], np.cumsum(x)])
    return (c[w:] - c[:-w]) / w


def _curves(groups, window, early):
    curves = {}
    for (strategy, value), g in groups.items():
        rewards = np.mean([r["rewards"] for r in g], axis=0)
        skills = np.mean([r["n_skills"] for r in g], axis=0)
        curves[setting_label(strategy, value)] = {
            "strategy": strategy, "value": value, "window": int(min(window, rewards.size)),
            "reward_moving_average": _moving_average(rewards, window).round(3).tolist(),
            "reward_running_mean": (np.cumsum(rewards) / np.arange(1, rewards.size + 1)).round(3).tolist(),
            "n_skills_first_episodes": skills[:early].round(3).tolist(),
        }
    return curves


# -- command line ------------------------------------------------------------------------------
def _numbers(text):
    if not text.strip():
        return ()
    try:
        return tuple(_number(x) for x in text.split(","))
    except ValueError:
        raise ValueError(f"expected comma-separated numbers, got {text!r}") from None


_numbers.__name__ = "comma-separated number list"  # named in argparse errors


def add_arguments(parser):
    add_runner_arguments(parser)
    parser.add_argument("--runs", type=int, default=None, metavar="N",
                        help="runs per setting (default 15; 3 with --quick)")
    parser.add_argument("--episodes", type=int, default=None, metavar="N",
                        help="episodes per run (default 1000; 40 with --quick)")
    parser.add_argument("--rho", type=_numbers, default=None, metavar="LIST",
                        help="OGAHC's rho values, comma-separated (default 0,1,2,4,6,10,15,20,30; '' for none)")
    parser.add_argument("--t-o", type=_numbers, default=None, metavar="LIST",
                        help="LGP's t_o values (default 1,2,5,10,15,20,30; '' for none)")
    parser.add_argument("--m", type=_numbers, default=None, metavar="LIST",
                        help="offline clustering's m values (default 5000,...,50000; '' for none)")
    parser.add_argument("--slip", type=float, default=0.0, metavar="P",
                        help="probability that a move goes in a uniformly random direction (default 0)")
    parser.add_argument("--replot", action="store_true",
                        help="run nothing: make the summary and figures again from the CSVs in --out")
    return parser


def run(args):
    return multitask_experiment(runs=args.runs, episodes=args.episodes, seed=args.seed, quick=args.quick,
                                rhos=args.rho, t_os=args.t_o, ms=args.m, slip=args.slip, out=args.out,
                                workers=args.workers,
                                scheduler=args.scheduler, progress=args.progress, replot=args.replot,
                                resume=args.resume)
