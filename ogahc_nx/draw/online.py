"""Small multiples of an online clustering run (Algorithm 2) over time."""
from collections.abc import Mapping

import networkx as nx
import numpy as np

from ..partitions import canonical_order, check_partition
from ..validation import check_arguments
from .layout import check_coords, node_positions
from .partition import draw_partition
from .styles import count_items, legend_handles

__all__ = ["draw_online"]


def draw_online(
    history,
    G=None,
    *,
    max_panels=6,
    ncols=3,
    pos=None,
    coords="xy",
    panel_size=3.2,
    show_seconds=True,
    suptitle="OGAHC partitions over time",
    **kwargs,
):
    r"""Small multiples of the partitions of an online clustering run.

    Parameters
    ----------
    history : sequence of records, or an object with a ``history`` attribute
        Records with ``n_transitions``, ``partition`` and (optional) ``seconds``, as
        attributes or keys (the ``history`` of :class:`ogahc_nx.OGAHC`).
    G : networkx.DiGraph, optional
        The (final) transition graph: gives edges and boundary states. Boundaries of
        early partitions are then taken over ``G``'s edges among the states clustered
        at that time. Without ``G`` only the states of the partitions are drawn.
    max_panels : int, default 6
        Number of panels: records evenly spread over the run, first and last included.
    ncols : int, default 3
    pos, coords
        As for :func:`draw_partition`; positions are computed once, over all states,
        and shared by every panel.
    panel_size : float, default 3.2
        Width and height of one panel in inches.
    show_seconds : bool, default True
        Add the records' ``seconds`` (clustering time) to the panel titles.
    suptitle : str, default "OGAHC partitions over time"
    **kwargs
        Passed to :func:`draw_partition` (e.g. ``weights``, ``betweenness``, ``cmap``).

    Returns
    -------
    matplotlib.figure.Figure
        One Axes per panel (titled with the number of transitions and clusters) and a
        figure legend.

    Raises
    ------
    ValueError
        If ``history`` is empty or ``max_panels`` is not a positive integer.
    TypeError
        If a record has no ``partition``.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from types import SimpleNamespace
    >>> from ogahc_nx.draw import draw_online
    >>> history = [SimpleNamespace(n_transitions=10, partition=[{(0, 0), (1, 0)}], seconds=0.1),
    ...            SimpleNamespace(n_transitions=20, partition=[{(0, 0)}, {(1, 0), (2, 0)}],
    ...                            seconds=0.2)]
    >>> fig = draw_online(history)
    >>> [ax.get_title() for ax in fig.axes]
    ['10 transitions, 1 cluster, 0.1 s', '20 transitions, 2 clusters, 0.2 s']
    """
    import matplotlib.pyplot as plt

    if hasattr(history, "history") and not isinstance(history, (list, tuple)):
        history = history.history
    history = list(history)
    if not history:
        raise ValueError("history is empty: nothing to draw")
    check_arguments("draw_online", max_panels=max_panels, ncols=ncols)
    check_coords(coords)
    picks = np.unique(np.linspace(0, len(history) - 1, min(len(history), max_panels)).round())
    records = [history[int(i)] for i in picks]
    partitions = []
    for i, rec in zip(picks, records):
        part = _field(rec, "partition", int(i))
        partitions.append(check_partition(part, G, name=f"history[{int(i)}].partition"))
    if G is None:
        G = nx.DiGraph()
        for part in partitions:
            for c in part:
                G.add_nodes_from(canonical_order(c))
        kwargs.setdefault("weights", None)
    positions, on_grid = node_positions(G, pos, coords)

    k = len(records)
    cols = min(ncols, k)
    rows = -(-k // cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(panel_size * cols + 1.5, panel_size * rows + 0.8),
        layout="constrained", squeeze=False,
    )
    for ax in axes.flat[k:]:
        ax.remove()
    kwargs.setdefault("legend", False)
    kwargs.setdefault("labels", False)  # small panels: the colours match across panels
    for ax, rec, part, i in zip(axes.flat, records, partitions, picks):
        n_transitions = _field(rec, "n_transitions", int(i), default=None)
        seconds = _field(rec, "seconds", int(i), default=None)
        parts = []
        if n_transitions is not None:
            parts.append(f"{n_transitions:,} transitions")
        parts.append(count_items(len(part), "cluster"))
        if seconds is not None and show_seconds:
            parts.append(f"{seconds:.2g} s")
        draw_partition(G, part, pos=positions, coords=coords, ax=ax, title=", ".join(parts),
                       **kwargs)
    shape = kwargs.get("node_shape") or ("s" if on_grid else "o")
    has_ring = kwargs.get("bottlenecks", True) is not False and G.number_of_edges() > 0
    has_stars = bool(kwargs.get("betweenness"))
    some_unclustered = any(sum(map(len, part)) < len(G) for part in partitions)
    handles = legend_handles(shape, [], has_ring, has_stars, some_unclustered,
                              "not yet clustered")
    if handles:
        fig.legend(handles=handles, loc="outside lower center", ncol=len(handles),
                   fontsize="small", frameon=False)
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def _field(record, name, i, default=...):
    if isinstance(record, Mapping):
        if name in record:
            return record[name]
    elif hasattr(record, name):
        return getattr(record, name)
    if default is ...:
        raise TypeError(f"history[{i}] has no {name!r} (attribute or key)")
    return default
