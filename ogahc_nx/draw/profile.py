r"""Drawing the stop profile: clusters and door ratio against ψ along the dendrogram."""
import math

import numpy as np

__all__ = ["draw_profile"]


def draw_profile(agg, *, ax=None, choice=None, psi=None, title=None):
    r"""Draw how many clusters each ψ gives, and their door ratio, with the chosen stop.

    Along the hierarchy of Algorithm 1, every threshold ψ stops at one level; the upper
    panel shows its number of clusters (a step function of ψ, log scale), the lower panel
    the level's door ratio (:mod:`ogahc_nx.stopping`: how much thinner the cuts between
    its clusters are than the cuts inside them; below the threshold, dashed, the level
    has doors). Levels that no ψ reaches (the merges before them were not in increasing
    order) are left out.

    Parameters
    ----------
    agg : ogahc_nx.Agglomeration or ogahc_nx.stopping.StopChoice
        An agglomeration run to the end (``agg.run()`` or ``agg.run(psi="auto")``), or a
        stop choice (its ``profile``).
    ax : sequence of two matplotlib.axes.Axes, optional
        The two panels; by default a new figure.
    choice : StopChoice, optional
        The stop to mark (default: ``agg.stop_`` if the agglomeration has one, else the
        automatic choice, computed).
    psi : float, optional
        A fixed threshold to mark as well (e.g. the paper's -0.075).
    title : str, optional

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
        The two panels.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import ogahc_nx as ox
    >>> rooms = [(0, 1, 2), (3, 4, 5)]
    >>> moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    >>> agg = ox.Agglomeration(ox.transition_graph(moves + [(2, 3, 3), (3, 2, 2)]))
    >>> P = agg.run(psi="auto")
    >>> axes = ox.draw.draw_profile(agg, psi=-0.075)
    >>> len(axes)
    2
    """
    import matplotlib.pyplot as plt

    from ..stopping import StopChoice, choose_stop

    if isinstance(agg, StopChoice):
        choice = agg if choice is None else choice
    elif choice is None:
        choice = getattr(agg, "stop_", None) or choose_stop(agg)
    p = choice.profile
    reach = p.psi_low < p.psi_high
    lo, hi = p.psi_low[reach], p.psi_high[reach]
    k, ratio = p.n_clusters[reach], p.door_ratio[reach]
    finite = np.concatenate([lo[np.isfinite(lo)], hi[np.isfinite(hi)]])
    span = (finite.min(), finite.max()) if len(finite) else (-1.0, 0.0)
    pad = 0.05 * (span[1] - span[0] or 1.0)
    left, right = span[0] - pad, span[1] + pad
    lo, hi = np.clip(lo, left, right), np.clip(hi, left, right)
    if ax is None:
        fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True,
                               gridspec_kw={"height_ratios": [3, 2]})
    ax = np.asarray(ax)
    top, bottom = ax[0], ax[1]
    top.hlines(k, lo, hi, color="C0", lw=2)  # one collection per panel, not one per level
    bottom.hlines(ratio, lo, hi, color="C1", lw=2)
    top.set_yscale("log")
    top.set_ylabel("clusters")
    bottom.set_ylabel("door ratio")
    bottom.set_ylim(0, 1.05)
    bottom.axhline(choice.threshold, color="0.4", ls="--", lw=1)
    bottom.text(right, choice.threshold, f" threshold {choice.threshold:g}", va="bottom",
                ha="right", fontsize=8, color="0.3")
    bottom.set_xlabel(r"threshold $\psi$ (merge while linkage $\leq \psi$)")
    bottom.set_xlim(left, right)
    label = f"auto: {choice.n_clusters} cluster{'s' if choice.n_clusters != 1 else ''}"
    if choice.psi_range is not None:
        a, b = (min(max(x, left), right) for x in choice.psi_range)
        for axis in (top, bottom):
            axis.axvspan(a, b, color="C2", alpha=0.2, lw=0)
        top.plot([], [], color="C2", alpha=0.4, lw=6, label=label)
    else:
        top.axhline(choice.n_clusters, color="C2", lw=1.5, label=label + " (no single psi)")
    if psi is not None and math.isfinite(psi):
        for axis in (top, bottom):
            axis.axvline(psi, color="C3", ls=":", lw=1.5)
        top.plot([], [], color="C3", ls=":", label=f"psi = {psi:g}")
    top.legend(loc="best", fontsize=8)
    top.set_title(title if title is not None else "Where to stop: clusters and door ratio by psi")
    return ax
