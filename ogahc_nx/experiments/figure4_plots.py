r"""The figures of the Figure 4 experiment (:mod:`ogahc_nx.experiments.figure4`).

:func:`plot_figure4` (average reward per episode against the parameter value),
:func:`plot_learning_curves` and :func:`plot_slip_sensitivity`, drawn from a summary of
:func:`~ogahc_nx.experiments.figure4.multitask_experiment` (or one read back from
``multitask.json``). All three are importable from :mod:`ogahc_nx.experiments.figure4`.
"""
import numpy as np

from .figure4_settings import PAPER, setting_label
from .runner import new_figure

__all__ = ["plot_figure4", "plot_learning_curves", "plot_slip_sensitivity"]


_STYLE = {"ogahc": dict(color="C2", marker="o", label="OGAHC ($\\rho$)"),
          "lgp": dict(color="C3", marker="s", label="LGP ($t_o$)"),
          "offline": dict(color="C0", marker="^", label="Offline clustering ($m$, top axis)"),
          "none": dict(color="0.35", label="no skills"),
          "predefined": dict(color="C1", label="predefined skills")}


def _runs(summary):
    """The number of runs per setting, as text ("15", or "3–15" for a sweep merged from parts)."""
    ns = {e["reward"]["n"] for e in summary["settings"]} or {summary["parameters"]["runs"]}
    return str(min(ns)) if len(ns) == 1 else f"{min(ns)}–{max(ns)}"


def plot_figure4(summary):
    """Figure 4 from a summary: average reward per episode vs parameter value, SEM error bars.

    ρ (OGAHC) and :math:`t_o` (LGP) share the bottom axis, m (offline clustering) has the
    top axis; no skills and predefined skills are horizontal bands (mean ± SEM).

    Parameters
    ----------
    summary : dict
        A summary of :func:`multitask_experiment` (or read back from ``multitask.json``).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from ogahc_nx.experiments.figure4 import multitask_experiment, plot_figure4
    >>> s = multitask_experiment(runs=2, episodes=3, rhos=(), t_os=(), ms=(), workers=1, progress=False)
    >>> fig = plot_figure4(s)
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    ['no skills', 'predefined skills']
    >>> print(fig.axes[0].get_title())
    mean $\\pm$ SEM over 2 runs of 3 episodes
    >>> plt.close(fig)
    """
    p = summary["parameters"]
    fig, ax = new_figure(figsize=(6.4, 4.4))
    top = None
    handles = []
    for s in ("none", "predefined"):
        e = next((e for e in summary["settings"] if e["strategy"] == s), None)
        if e is None:
            continue
        m, sem = e["reward"]["mean"], e["reward"]["sem"] or 0.0
        ax.axhspan(m - sem, m + sem, color=_STYLE[s]["color"], alpha=0.25, lw=0)
        handles.append(ax.axhline(m, color=_STYLE[s]["color"], lw=1.2, ls="--", label=_STYLE[s]["label"]))
    for s in ("ogahc", "lgp", "offline"):
        es = sorted((e for e in summary["settings"] if e["strategy"] == s), key=lambda e: e["value"])
        if not es:
            continue
        x = [e["value"] for e in es]
        y = [e["reward"]["mean"] for e in es]
        yerr = [e["reward"]["sem"] or 0.0 for e in es]
        target = ax
        if s == "offline":
            top = ax.twiny()
            target = top
        handles.append(target.errorbar(x, y, yerr=yerr, capsize=3, lw=1.2, ms=5, **_STYLE[s]))
    ax.set_xlabel(r"$\rho$ (OGAHC), $t_o$ (LGP)")
    ax.set_ylabel("average reward per episode")
    ax.grid(True, alpha=0.3)
    if top is not None:
        top.set_xlabel("$m$ (offline clustering)")
        ms = p["ms"]
        pad = 0.05 * (max(ms) - min(ms)) if len(ms) > 1 else 0.5 * ms[0]
        top.set_xlim(min(ms) - pad, max(ms) + pad)
    xs = list(p["rhos"]) + list(p["t_os"])
    if len(xs) > 1:
        pad = 0.05 * (max(xs) - min(xs))
        ax.set_xlim(min(xs) - pad, max(xs) + pad)
    _mark_off_scale(ax, summary["settings"])
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8, framealpha=0.8)
    slip = f", slip {p['slip']:g}" if p.get("slip") else ""
    ax.set_title(f"mean $\\pm$ SEM over {_runs(summary)} runs of {p['episodes']:,} episodes{slip}", fontsize=9)
    fig.set_size_inches(8.6, 4.4)
    fig.tight_layout()
    return fig


#: A setting that lost more than this many times the gain of predefined skills over none
#: (``gain_share`` below minus this) is drawn off the scale: to scale it would squash every
#: other setting into one line.
OFF_SCALE_GAIN_SHARE = 1.0


def _mark_off_scale(ax, settings):
    """Limit the y-axis to the settings on the scale; mark the others, with their value, below."""
    off = [e for e in settings if e.get("gain_share") is not None and e["gain_share"] < -OFF_SCALE_GAIN_SHARE]
    kept = [e for e in settings if e not in off]
    if not off or not kept:
        return
    low = min(e["reward"]["mean"] - (e["reward"]["sem"] or 0.0) for e in kept)
    high = max(e["reward"]["mean"] + (e["reward"]["sem"] or 0.0) for e in kept)
    span = (high - low) or 1.0
    ax.set_ylim(low - 0.4 * span, high + 0.1 * span)
    for e in off:
        sem = e["reward"]["sem"] or 0.0
        ax.annotate(f"{e['label']}: {e['reward']['mean']:,.0f} ± {sem:,.0f}\n(off the scale, below)",
                    xy=(e["value"], low - 0.4 * span), xytext=(e["value"], low - 0.27 * span),
                    ha="center", fontsize=8, color=_STYLE[e["strategy"]]["color"],
                    arrowprops=dict(arrowstyle="->", color=_STYLE[e["strategy"]]["color"]))


def _episode_ticks(axis, first, last):
    """Readable ticks on a log axis of episodes: ``first``, then 1, 2, 5, 10, ... up to ``last``."""
    from matplotlib.ticker import FixedLocator, NullFormatter

    ticks = [first] + [m * 10 ** k for k in range(7) for m in (1, 2, 5) if first * 1.3 < m * 10 ** k <= last]
    axis.xaxis.set_major_locator(FixedLocator(ticks))
    axis.xaxis.set_major_formatter(lambda v, _: f"{v:g}")
    axis.xaxis.set_minor_formatter(NullFormatter())


def plot_learning_curves(summary, *, labels=None):
    """Learning curves: moving-average and running-average reward, skills of the first episodes.

    Left: reward per episode, moving average; middle: average reward per episode over the
    first e episodes (at the last episode this is the score of Figure 4); both on log
    axes (of the episode and of minus the reward, the number of steps). Right: mean number of skills at the end of each of the first episodes.
    By default the baselines, OGAHC with ρ = 10 (or its best ρ) and the best offline and
    LGP settings.

    Parameters
    ----------
    summary : dict
        A summary of :func:`multitask_experiment` (or read back from ``multitask.json``).
    labels : sequence of str, optional
        The settings to draw, by label (``"none"``, ``"ogahc rho=10"``, ...); labels
        the summary lacks are left out.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from ogahc_nx.experiments.figure4 import multitask_experiment, plot_learning_curves
    >>> s = multitask_experiment(runs=2, episodes=3, rhos=(), t_os=(), ms=(), workers=1, progress=False)
    >>> fig = plot_learning_curves(s, labels=["predefined", "ogahc rho=10"])
    >>> [t.get_text() for t in fig.axes[1].get_legend().get_texts()]  # (and in the left panel)
    ['predefined']
    >>> [ax.get_xlabel() for ax in fig.axes]
    ['episode', 'episode', 'episode']
    >>> plt.close(fig)
    """
    curves = summary["curves"]
    if labels is None:
        labels = ["none", "predefined"]
        best = summary["best"]
        rho = 10 if "ogahc rho=10" in curves else best.get("ogahc", {}).get("value")
        if rho is not None:
            labels.append(setting_label("ogahc", rho))
        for s in ("offline", "lgp"):
            if s in best:
                labels.append(setting_label(s, best[s]["value"]))
    labels = [k for k in labels if k in curves]
    from matplotlib.ticker import FuncFormatter

    fig, (left, middle, right) = new_figure(1, 3, figsize=(13.0, 4.0))
    window = None
    for k in labels:
        c = curves[k]
        color = _STYLE[c["strategy"]]["color"]
        y = -np.asarray(c["reward_moving_average"])
        window = c["window"]
        left.plot(np.arange(len(y)) + window, y, color=color, lw=1.2, label=k)
        y = -np.asarray(c["reward_running_mean"])
        middle.plot(np.arange(1, len(y) + 1), y, color=color, lw=1.2, label=k)
        n = c["n_skills_first_episodes"]
        right.plot(np.arange(1, len(n) + 1), n, color=color, lw=1.2, marker=".", ms=3, label=k)
    negative = FuncFormatter(lambda v, _: f"{-v:g}")
    for ax in (left, middle):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.invert_yaxis()  # higher reward (fewer steps) up
        ax.yaxis.set_major_formatter(negative)
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{-v:g}" if str(int(v))[0] in "25" else ""))
        ax.set_xlabel("episode")
        ax.grid(True, which="both", alpha=0.3)
    if labels:
        n_episodes = len(curves[labels[0]]["reward_running_mean"])
        _episode_ticks(left, window, window + len(curves[labels[0]]["reward_moving_average"]) - 1)
        _episode_ticks(middle, 1, n_episodes)
    left.set_ylabel(f"reward per episode (moving average of {window})")
    middle.set_ylabel("average reward per episode up to this episode")
    for ax in (left, middle):
        ax.legend(loc="lower right", fontsize=8, frameon=False)
    right.set_xlabel("episode")
    right.set_ylabel("skills at the end of the episode")
    right.grid(True, alpha=0.3)
    p = summary["parameters"]
    slip = f", slip {p['slip']:g}" if p.get("slip") else ""
    fig.suptitle(f"Learning curves, mean over {_runs(summary)} runs{slip}", fontsize=10)
    fig.tight_layout()
    return fig


def plot_slip_sensitivity(summaries, *, labels=("none", "predefined", "ogahc rho=10")):
    """Average reward per episode against the maze's slip, one line per setting.

    ``summaries`` are sweep summaries (:func:`multitask_experiment`) of different
    ``slip``; each setting in ``labels`` is drawn where a summary has it (mean ± SEM), the
    paper's numbers of the baselines and of OGAHC (ρ = 10) as dotted lines.

    Parameters
    ----------
    summaries : iterable of dict
        Summaries of :func:`multitask_experiment` (or read back from
        ``multitask.json``); only ``summary["parameters"]["slip"]`` (0 if absent) and
        the ``label`` and ``reward`` of ``summary["settings"]`` are read.
    labels : sequence of str, default ("none", "predefined", "ogahc rho=10")
        The settings to draw, by label; labels no summary has are left out.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    Two summaries reduced to what the plot reads:

    >>> import matplotlib.pyplot as plt
    >>> from ogahc_nx.experiments.figure4 import plot_slip_sensitivity
    >>> summaries = [{"parameters": {"slip": slip}, "settings": [{"label": "none", "reward": {"mean": m, "sem": 2.0}}]}
    ...              for slip, m in ((0.0, -330.0), (0.175, -395.0))]
    >>> fig = plot_slip_sensitivity(summaries, labels=("none",))
    >>> sorted(t.get_text() for t in fig.axes[0].get_legend().get_texts())
    ['none (ours)', 'none (paper)']
    >>> plt.close(fig)
    """
    fig, ax = new_figure(figsize=(6.0, 4.2))
    paper = {"none": PAPER["none"]["mean"], "predefined": PAPER["predefined"]["mean"],
             "ogahc rho=10": PAPER["ogahc"]["mean"]}
    for label in labels:
        points = sorted((s["parameters"].get("slip", 0.0), e["reward"]) for s in summaries
                        for e in s["settings"] if e["label"] == label)
        if not points:
            continue
        strategy = label.split()[0]
        color = _STYLE[strategy]["color"]
        ax.errorbar([x for x, _ in points], [r["mean"] for _, r in points], yerr=[r["sem"] or 0.0 for _, r in points],
                    color=color, marker="o", ms=4, capsize=3, lw=1.2, label=f"{label} (ours)")
        if label in paper:
            ax.axhline(paper[label], color=color, ls=":", lw=1.0, label=f"{label} (paper)")
    ax.set_xlabel("slip: probability of a uniformly random move")
    ax.set_ylabel("average reward per episode (1,000 episodes)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower left", framealpha=0.8)
    fig.tight_layout()
    return fig
