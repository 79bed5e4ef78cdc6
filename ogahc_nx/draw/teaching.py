r"""Teaching pictures: Algorithm 1's contracted cluster graph, accordance curves, sliders.

* :func:`draw_contraction`: the cluster graph Algorithm 1 works on after some merges
  (:attr:`ogahc_nx.Agglomeration.cluster_graph`), clusters at their states' mean position.
* :func:`draw_accordance_curves`: accordance over time and averaged over time per setting,
  as in Figure 2.
* :func:`draw_skill_prototype`: a skill prototype (Section 3.5) on a grid: initiation set
  and target, termination probability, pseudo reward.
* :func:`explore`: one static draw, plus sliders for the parameters where widgets can be
  shown (the notebooks' interactive cells).
"""
import networkx as nx
import numpy as np

from .layout import check_coords, is_real, grid_positions
from .styles import count_items

__all__ = ["draw_contraction", "draw_accordance_curves", "draw_skill_prototype", "explore"]


def draw_contraction(H, members, *, coords="xy", ax=None, node_scale=40.0, title=None):
    r"""Draw the contracted cluster graph of Algorithm 1 after some merges: one disc per cluster.

    This is the graph Algorithm 1 works on (:attr:`ogahc_nx.Agglomeration.cluster_graph`,
    sizes and masses as stored there). Each cluster is placed at the mean grid position of
    its states; its disc's area is proportional to its size and labelled with it, and the
    edge between two clusters is labelled with :math:`c(A, B) + c(B, A)` (width grows with
    it).

    Parameters
    ----------
    H : networkx.DiGraph
        A cluster graph such as :attr:`ogahc_nx.Agglomeration.cluster_graph`: nodes with
        a ``"size"``, edges with a ``"mass"`` :math:`c(A, B)`.
    members : mapping or callable
        The states of each cluster: ``members[c]`` or ``members(c)`` (e.g.
        :meth:`ogahc_nx.Agglomeration.members`). The states must be grid coordinates.
    coords : {"xy", "rowcol"}, default "xy"
        How the states are read (see :func:`grid_positions`).
    ax : matplotlib.axes.Axes, optional
    node_scale : float, default 40
        Marker area (points²) per state of a cluster.
    title : str, optional
        By default the number of clusters; ``""`` for none.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.draw import draw_contraction
    >>> G = ox.transition_graph([((0, 0), "r", (1, 0)), ((1, 0), "l", (0, 0)),
    ...                          ((1, 0), "r", (2, 0)), ((2, 0), "l", (1, 0))])
    >>> agg = ox.Agglomeration(G)
    >>> _ = next(agg.steps())
    >>> ax = draw_contraction(agg.cluster_graph, agg.members)
    >>> ax.get_title()
    '2 clusters'
    """
    import matplotlib.pyplot as plt

    check_coords(coords)
    get = members if callable(members) else members.__getitem__
    U = nx.Graph()
    U.add_nodes_from(H)
    for c, d, m in H.edges(data="mass"):
        if c != d:
            U.add_edge(c, d, mass=U.edges[c, d]["mass"] + m if U.has_edge(c, d) else m)
    pos = {}
    for c in U:
        grid = grid_positions(get(c), coords)
        if grid is None:
            raise ValueError(f"members of cluster {c!r} are not grid coordinates; "
                             "draw_contraction places clusters at their states' mean position")
        pos[c] = tuple(np.mean(list(grid.values()), axis=0))
    if ax is None:
        _, ax = plt.subplots()
    masses = [U.edges[e]["mass"] for e in U.edges]
    nx.draw_networkx_edges(U, pos, ax=ax, width=[0.5 + m / 2 for m in masses], edge_color="0.5")
    nx.draw_networkx_nodes(U, pos, ax=ax, node_size=[node_scale * H.nodes[c].get("size", 1) for c in U],
                           node_color="#9ecae1", edgecolors="k")
    nx.draw_networkx_labels(U, pos, labels={c: H.nodes[c].get("size", "") for c in U}, ax=ax, font_size=8)
    nx.draw_networkx_edge_labels(U, pos, edge_labels={e: f"{U.edges[e]['mass']:g}" for e in U.edges},
                                 ax=ax, font_size=7)
    if coords == "rowcol":
        ax.invert_yaxis()
    ax.set_title(count_items(U.number_of_nodes(), "cluster") if title is None else title)
    ax.set_axis_off()
    return ax


def draw_accordance_curves(times, curves, *, shown=None, parameters=None, colors=None, fig=None, title=None):
    r"""Accordance over time and averaged over time, per setting, as in Figure 2.

    Upper panel: the mean over runs at each time, with a band of ± one standard error
    of the mean, for the settings in ``shown``. Lower panels, one per method: the
    average over time of each setting (mean ± SEM over runs).

    Parameters
    ----------
    times : sequence of int, length T
        The measurement times (x axis of the upper panel).
    curves : mapping
        ``{(method, value): array of shape (n_runs, T)}``, e.g.
        ``{("OGAHC", 1): ..., ("offline", 4000): ...}``; settings of one method share a
        lower panel, in the mapping's order.
    shown : collection of keys, optional
        The settings drawn in the upper panel (default: all).
    parameters : mapping, optional
        ``{method: parameter name}`` for the labels, e.g. ``{"OGAHC": "rho"}`` gives
        "OGAHC, rho = 1" and the lower axis label "OGAHC: rho".
    colors : mapping, optional
        ``{method: colour}`` of the lower panels; the upper panel uses ``viridis`` for
        the first method and shades of red for the others.
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw on; by default a new one.
    title : str, optional
        Title of the upper panel.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.draw import draw_accordance_curves
    >>> curves = {("OGAHC", 0): np.array([[0.5, 0.9], [0.6, 0.8]]),
    ...           ("offline", 1): np.array([[0.2, 0.7], [0.2, 0.9]])}
    >>> fig = draw_accordance_curves([1, 2], curves)
    >>> len(fig.axes)
    3
    """
    import matplotlib.pyplot as plt

    times = np.asarray(times)
    data = {k: np.atleast_2d(np.asarray(v, dtype=float)) for k, v in curves.items()}
    for key, v in data.items():
        if v.shape[1] != len(times):
            raise ValueError(f"curves[{key!r}] has {v.shape[1]} columns for {len(times)} times")
    methods = list(dict.fromkeys(method for method, _ in data))
    shown = list(data) if shown is None else [k for k in data if k in set(shown)]
    colors = dict(colors or {})
    parameters = dict(parameters or {})

    def label(key):
        method, value = key
        return f"{method}, {parameters[method]} = {value}" if method in parameters else f"{method}, {value}"

    if fig is None:
        fig = plt.figure(figsize=(12, 7.5), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1.15, 1])
    ax = top.subplots()
    first = [k for k in shown if k[0] == methods[0]]
    others = [k for k in shown if k[0] != methods[0]]
    palette = dict(zip(first, plt.cm.viridis(np.linspace(0, 0.9, max(len(first), 1)))))
    palette |= dict(zip(others, plt.cm.autumn(np.linspace(0, 0.6, max(len(others), 1)))))
    styles = ["--", ":", "-.", (0, (5, 1))]
    for key in shown:
        v = data[key]
        mean = v.mean(axis=0)
        ls = "-" if key[0] == methods[0] else styles[others.index(key) % len(styles)]
        ax.plot(times, mean, color=palette[key], ls=ls, label=label(key))
        if len(v) > 1:
            sem = v.std(axis=0, ddof=1) / np.sqrt(len(v))
            ax.fill_between(times, mean - sem, mean + sem, color=palette[key], alpha=0.15)
    ax.set_xlabel("transitions observed")
    ax.set_ylabel("accordance")
    n_runs = max(len(v) for v in data.values())
    ax.set_title(title or f"Accordance over time (mean ± s.e.m. over {n_runs} runs)")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    lows = np.atleast_1d(bottom.subplots(1, len(methods), sharey=True))
    for axis, method in zip(lows, methods):
        keys = [k for k in data if k[0] == method]
        per_run = [data[k].mean(axis=1) for k in keys]
        sems = [r.std(ddof=1) / np.sqrt(len(r)) if len(r) > 1 else 0.0 for r in per_run]
        axis.errorbar(range(len(keys)), [r.mean() for r in per_run], yerr=sems, marker="o", capsize=3,
                      color=colors.get(method, "tab:blue" if method == methods[0] else "crimson"))
        axis.set_xticks(range(len(keys)), [str(k[1]) for k in keys])
        axis.set_xlabel(f"{method}: {parameters[method]}" if method in parameters else method)
        axis.grid(axis="y", alpha=0.3)
    lows[0].set_ylabel("average accordance over time")
    bottom.suptitle("Average over the whole run")
    return fig


def draw_skill_prototype(prototype, cells, *, shape=None, reward=-1.0, axes=None, title=None):
    r"""Draw a skill prototype on a grid: its initiation set and target, :math:`\beta`, and :math:`R`.

    Three panels, one value per cell (cells not in ``cells``, e.g. walls, stay white):
    the role of each cell (initiation set :math:`I`, target, elsewhere), the termination
    probability :math:`\beta(s)` and the pseudo reward :math:`R(s, a, r, s')` for
    *entering* :math:`s'` with external reward ``reward`` (the prototypes' rewards depend
    on :math:`s'` only).

    Parameters
    ----------
    prototype : ogahc_nx.SkillPrototype
        E.g. one of :func:`ogahc_nx.skill_prototypes`; its states must be ``(row, column)``
        cells.
    cells : iterable of (int, int)
        The cells to colour (e.g. the floor cells of a maze).
    shape : (int, int), optional
        Rows and columns of the grid; by default just large enough for ``cells``.
    reward : float, default -1
        The external reward :math:`r` of the pseudo-reward panel.
    axes : sequence of three matplotlib.axes.Axes, optional
        By default a new figure with one row of three panels.
    title : str, optional
        Prefix of the panel titles; by default the skill's kind and clusters.

    Returns
    -------
    list of matplotlib.axes.Axes
        The three panels.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.draw import draw_skill_prototype
    >>> cells = [(0, c) for c in range(5)]
    >>> G = ox.transition_graph([(s, d, t) for s in cells for d, t in
    ...                          [("l", (0, s[1] - 1)), ("r", (0, s[1] + 1))] if t in cells])
    >>> (skill,) = ox.skill_prototypes(G, [{(0, 0), (0, 1)}, {(0, 2), (0, 3), (0, 4)}])
    >>> axes = draw_skill_prototype(skill, cells)
    >>> [ax.get_title().split(": ")[1] for ax in axes]
    ['initiation set and target', 'termination β(s)', 'pseudo reward for entering s′']
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    cells = list(cells)
    if not cells:
        raise ValueError("cells is empty: nothing to draw")
    if shape is None:
        shape = tuple(int(max(cell[i] for cell in cells)) + 1 for i in (0, 1))

    def on_grid(value):
        grid = np.full(shape, np.nan)
        for cell in cells:
            grid[cell] = value(cell)
        return grid

    if axes is None:
        _, axes = plt.subplots(1, 3, figsize=(14, 4.8), layout="constrained")
    axes = list(axes)
    if len(axes) != 3:
        raise ValueError(f"axes must be three Axes, got {len(axes)}")
    role = on_grid(lambda c: 2 if c in prototype.target else 1 if c in prototype.initiation_set else 0)
    axes[0].imshow(role, cmap=ListedColormap(["#e0e0e0", "#6baed6", "#d62728"]), vmin=0, vmax=2)
    axes[0].legend(handles=[Patch(color="#6baed6", label="initiation set I"),
                            Patch(color="#d62728", label="target"),
                            Patch(color="#e0e0e0", label="elsewhere")],
                   loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize="small", frameon=False)
    im = axes[1].imshow(on_grid(prototype.termination), cmap=ListedColormap(["#9ecae1", "#252525"]),
                        vmin=0, vmax=1)
    # the meaning of a colour is in the title and the tick labels: a colourbar label here
    # would sit next to the third panel and read as its axis label
    bar = plt.colorbar(im, ax=axes[1], shrink=0.8)
    bar.set_ticks([0.25, 0.75], labels=["0\n(keep going)", "1\n(stop)"])
    im = axes[2].imshow(on_grid(lambda c: prototype.pseudo_reward(None, None, reward, c)), cmap="RdYlGn")
    plt.colorbar(im, ax=axes[2], shrink=0.8, label=f"$R(s, a, {reward:g}, s')$")
    prefix = f"{prototype.kind} skill {prototype.clusters}" if title is None else title
    for ax, what in zip(axes, ["initiation set and target", "termination β(s)", "pseudo reward for entering s′"]):
        ax.set_title(f"{prefix}: {what}", fontsize=10)
        ax.set_xlabel("column")
    axes[0].set_ylabel("row")
    return axes


def explore(func, /, defaults=None, **params):
    r"""Draw once with the defaults, and add sliders for the parameters where widgets can be shown.

    ``func`` is first called with the default values as ordinary cell output, so the
    result is visible in every rendering of an executed notebook (a headless run such
    as the test suite's, a static page). In a Jupyter kernel with ipywidgets installed
    (the ``notebooks`` extra), a selection slider per parameter follows; moving one
    calls ``func`` again and shows its new output under the sliders, and the first
    output above them is cleared (it no longer matches the sliders).

    Parameters
    ----------
    func : callable
        Called with one keyword argument per parameter; it draws or prints.
    defaults : mapping, optional
        Start value per parameter (default: the first of its values).
    **params : sequence
        The values each parameter may take (a slider's stops, in order).

    Returns
    -------
    object
        Without widgets, ``func``'s return value; with widgets None: the sliders are
        displayed, not returned, so a cell that ends with the call shows them once.

    Examples
    --------
    >>> from ogahc_nx.draw import explore
    >>> _ = explore(lambda rho: print("rho =", rho), rho=[0, 1, 10], defaults={"rho": 1})
    rho = 1
    """
    defaults = dict(defaults or {})
    unknown = set(defaults) - set(params)
    if unknown:
        raise ValueError(f"defaults for unknown parameters {sorted(unknown)!r}")
    values = {}
    for name, options in params.items():
        options = list(options)
        if not options:
            raise ValueError(f"parameter {name!r} needs at least one value")
        start = defaults.get(name, options[0])
        if start not in options:
            raise ValueError(f"default {start!r} of {name!r} is not one of its values {options!r}")
        values[name] = (options, start)
    kernel = _in_kernel()
    try:
        import ipywidgets
    except ImportError:
        kernel = False
    if not kernel:
        return func(**{name: start for name, (_, start) in values.items()})
    from IPython.display import display
    from IPython.utils.capture import capture_output

    # the first draw, re-shown under display ids so that the first slider move can clear it
    with capture_output() as first:
        func(**{name: start for name, (_, start) in values.items()})
    shown = [({"text/plain": text}, {}) for text in (first.stdout, first.stderr) if text]
    shown += [(output.data, output.metadata) for output in first.outputs]
    handles = [display(data, metadata=metadata, raw=True, display_id=True) for data, metadata in shown]

    sliders = {name: ipywidgets.SelectionSlider(options=[(f"{v:g}" if is_real(v) else str(v), v)
                                                          for v in options],
                                                 value=start, description=name, continuous_update=False)
               for name, (options, start) in values.items()}
    out = ipywidgets.Output()

    def redraw(_change):
        while handles:
            handle = handles.pop()
            if handle is not None:
                handle.update({"text/plain": ""}, raw=True)
        with out:
            out.clear_output(wait=True)
            func(**{name: slider.value for name, slider in sliders.items()})

    for slider in sliders.values():
        slider.observe(redraw, names="value")
    display(ipywidgets.VBox([*sliders.values(), out]))


def _in_kernel():
    """Whether we run in a Jupyter kernel (where widgets can be displayed)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and hasattr(shell, "kernel")
