"""Colours, glyphs, legends and labels of clusters, shared by the drawing functions.

Internal to :mod:`ogahc_nx.draw` (:func:`cluster_styles`, :data:`KELLY_COLORS`,
:data:`GLYPHS`, :data:`LEGEND_LIMIT` and :data:`LABEL_LIMIT` are public there).
"""
import numpy as np

from ..partitions import canonical_order

__all__ = ["cluster_styles", "KELLY_COLORS", "GLYPHS", "LABEL_LIMIT", "LEGEND_LIMIT"]

UNCLUSTERED = "0.85"
_GLYPHS_GID = "ogahc_nx.glyphs"

#: Colours of maximum contrast (Kelly 1965; without white, black and grey), the default
#: palette beyond 10 clusters: no two of them are light and dark shades of one hue, as
#: the pairs of ``tab20`` are.
KELLY_COLORS = (
    "#f3c300", "#875692", "#f38400", "#a1caf1", "#be0032", "#c2b280", "#008856",
    "#e68fac", "#0067a5", "#f99379", "#604e97", "#f6a600", "#b3446c", "#dcd300",
    "#882d17", "#8db600", "#654522", "#e25822", "#2b3d26",
)
#: Glyphs drawn on the states of a cluster once the colours run out: cluster style k is
#: colour ``k % n_colours`` with glyph ``k // n_colours`` (none for the first round).
GLYPHS = ("", "x", "+", "o", "^", "s", "v", "D", "1", "*")
#: Clusters listed in the legend; beyond, clusters are labelled on the drawing.
LEGEND_LIMIT = 20
#: Clusters labelled on the drawings (by number; in the cluster graph also their sizes and
#: the lines' masses); beyond, the drawings have no per-cluster text. Every text costs
#: its own layout and rendering (milliseconds each): thousands of them took minutes to
#: draw, and would cover the picture anyway. The colours, rings and stars stay.
LABEL_LIMIT = 100


def cluster_styles(G, clusters, *, cmap=None):
    """The colour and glyph of every cluster, as :func:`draw_partition` draws them.

    Clusters are ranked in the canonical order of their smallest state, so the styles do
    not depend on the order of ``clusters`` and stay put while clusters grow. Up to as
    many clusters as the palette has colours, the cluster of rank r gets colour r.
    Beyond, every cluster (in rank order) gets the first unused (colour, glyph) style
    whose colour no already styled neighbouring cluster (one joined by an edge of ``G``)
    has, if there is one.

    Parameters
    ----------
    G : networkx.Graph
    clusters : list of sets
    cmap : str or colormap, optional
        As for :func:`draw_partition`.

    Returns
    -------
    order : list of int
        Cluster indices by rank.
    color_of : dict
        ``{cluster index: hex colour}``.
    glyph_of : dict
        ``{cluster index: index into GLYPHS}`` (0: no glyph).

    Examples
    --------
    >>> import networkx as nx
    >>> from ogahc_nx.draw import cluster_styles
    >>> G = nx.path_graph(25)
    >>> order, colour, glyph = cluster_styles(G, [{i} for i in range(25)])
    >>> len({(colour[i], glyph[i]) for i in order}), max(glyph.values())
    (25, 1)
    >>> all(colour[i] != colour[i + 1] for i in range(24))
    True
    """
    firsts = [canonical_order(c)[0] for c in clusters]
    rank = {v: i for i, v in enumerate(canonical_order(firsts))}
    order = sorted(range(len(clusters)), key=lambda i: rank[firsts[i]])
    palette = _palette(cmap, len(clusters))
    n_colors = len(dict.fromkeys(palette))
    if len(clusters) <= n_colors:
        return order, {i: palette[r] for r, i in enumerate(order)}, {i: 0 for i in order}
    colours = list(dict.fromkeys(palette))
    label = {v: i for i, c in enumerate(clusters) for v in c}
    neighbours = {i: set() for i in order}
    for u, v in G.edges():
        a, b = label.get(u), label.get(v)
        if a is not None and b is not None and a != b:
            neighbours[a].add(b)
            neighbours[b].add(a)
    styles = [(c, g) for g in range(len(GLYPHS)) for c in range(len(colours))]
    used, color_of, glyph_of = set(), {}, {}
    for i in order:
        taken = {color_of[j] for j in neighbours[i] if j in color_of}
        free = [st for st in styles if st not in used]
        if not free:  # more clusters than styles: reuse them
            used.clear()
            free = styles
        pick = next((st for st in free if colours[st[0]] not in taken), free[0])
        used.add(pick)
        color_of[i], glyph_of[i] = colours[pick[0]], pick[1]
    return order, color_of, glyph_of


def count_items(n, one, many=None):
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _palette(cmap, n):
    import matplotlib as mpl
    from matplotlib.colors import ListedColormap, to_hex

    if cmap is None:
        colors = list(mpl.colormaps["tab10"].colors) if n <= 10 else list(KELLY_COLORS)
    else:
        try:
            cm = mpl.colormaps[cmap] if isinstance(cmap, str) else cmap
        except KeyError:
            raise ValueError(f"unknown cmap {cmap!r}") from None
        if not callable(cm):
            raise ValueError(f"cmap must be a colormap name or object, got {cmap!r}")
        if isinstance(cm, ListedColormap) and cm.N < 64:
            colors = list(cm.colors)
        else:
            colors = [cm(x) for x in np.linspace(0, 1, max(n, 1))]
    colors = [to_hex(c) for c in colors]
    return colors if cmap is None else [colors[i % len(colors)] for i in range(n)]


def handle_label(h):
    return (h[0] if isinstance(h, tuple) else h).get_label()


def draw_glyphs(ax, nodes, xy, label, glyph_of, size):
    """Overlay the glyphs of clusters styled past the first round of colours."""
    by_glyph = {}
    for k, v in enumerate(nodes):
        g = glyph_of.get(label.get(v), 0) if v in label else 0
        if g:
            by_glyph.setdefault(g, []).append(k)
    for g, idx in sorted(by_glyph.items()):
        m = GLYPHS[g]
        hollow = m in "o^svD"
        style = dict(c="none", edgecolors="black") if hollow else dict(c="black")
        art = ax.scatter(xy[idx, 0], xy[idx, 1], s=np.asarray(size)[idx] if np.ndim(size) else size,
                         marker=m, zorder=2.5,
                         linewidths=0.8, **style)
        art.set_gid(_GLYPHS_GID)
    return bool(by_glyph)


def label_clusters(ax, clusters, positions, order):
    """Write each cluster's index at its state nearest the cluster's mean position."""
    import matplotlib.patheffects as pe

    for i in order:
        pts = np.array([positions[v] for v in clusters[i]], dtype=float).reshape(-1, 2)
        if not len(pts):
            continue
        centre = pts.mean(axis=0)
        x, y = pts[((pts - centre) ** 2).sum(axis=1).argmin()]
        ax.annotate(str(i), (x, y), ha="center", va="center", fontsize="small",
                    fontweight="bold", zorder=4,
                    path_effects=[pe.withStroke(linewidth=2.5, foreground="white")])


def legend_handles(shape, clusters, ring, stars, unclustered, unclustered_label, *,
                    terminal=False):
    from matplotlib.lines import Line2D

    def marker(label, **kw):
        style = dict(marker=shape, ls="none", markersize=9, markerfacecolor="white",
                     markeredgecolor="none")
        style.update(kw)
        return Line2D([], [], label=label, **style)

    handles = []
    for entry in clusters:
        c, name = entry[0], entry[1]
        glyph = entry[2] if len(entry) > 2 else 0
        base = marker(name, markerfacecolor=c)
        if glyph:
            handles.append((base, _glyph_line(glyph)))
        else:
            handles.append(base)
    if unclustered:
        handles.append(marker(unclustered_label, markerfacecolor=UNCLUSTERED))
    if ring:
        handles.append(marker("boundary state", markeredgecolor="black", markeredgewidth=1.5))
    if stars:
        handles.append(marker("betweenness maximum", marker="*", markersize=12,
                              markeredgecolor="black", markeredgewidth=0.8))
    if terminal:
        handles.append(marker("terminal state", marker="X", markersize=8,
                              markerfacecolor="black", markeredgecolor="white"))
    return handles


def _glyph_line(glyph):
    from matplotlib.lines import Line2D

    return Line2D([], [], ls="none", marker=GLYPHS[glyph], markersize=5,
                  markerfacecolor="none" if GLYPHS[glyph] in "o^svD" else "black",
                  markeredgecolor="black", markeredgewidth=1.0)
