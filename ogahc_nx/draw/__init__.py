r"""Drawing partitions, bottlenecks and dendrograms of transition graphs.

* :func:`draw_partition`: states coloured by cluster, boundary states :math:`b_G(A, B)`
  ringed, betweenness maxima starred, edges shaded by weight.
* :func:`draw_cluster_graph`: one node per cluster (sized by :math:`|A|`), edges weighted by
  the connectivity mass :math:`c(A, B)` and labelled with the boundary pairs.
* :func:`draw_online`: small multiples of an OGAHC run (Algorithm 2) over time.
* :func:`draw_dendrogram`: the merge tree of Algorithm 1 from a SciPy linkage matrix.
* :func:`draw_profile`: clusters and door ratio against ψ, with the automatic stop.
* teaching pictures (module ``teaching``): :func:`draw_contraction` (Algorithm 1's own
  cluster graph after some merges), :func:`draw_accordance_curves`, :func:`draw_skill_prototype`
  (initiation set, termination and pseudo reward of a skill on a grid) and :func:`explore`
  (sliders that degrade to one static draw).

Matplotlib is imported when a function is called, never at import time, and nothing here
calls ``plt.show()``: the functions return their Axes (or Figure) to the caller.

Modules: ``partition``, ``cluster_graph``, ``online``, ``dendrogram``, ``profile`` (one picture each),
``styles`` (colours, glyphs, legends shared by them), ``layout`` (positions) and
``teaching`` (the notebooks' pictures).
"""
from .cluster_graph import draw_cluster_graph
from .dendrogram import draw_dendrogram
from .layout import KAMADA_KAWAI_LIMIT, cluster_layout, grid_positions, grid_shape_cells
from .online import draw_online
from .partition import draw_partition
from .profile import draw_profile
from .styles import GLYPHS, KELLY_COLORS, LABEL_LIMIT, LEGEND_LIMIT, cluster_styles
from .teaching import draw_accordance_curves, draw_contraction, draw_skill_prototype, explore

__all__ = ["draw_partition", "draw_cluster_graph", "draw_online", "draw_dendrogram", "draw_profile",
           "grid_positions", "grid_shape_cells", "cluster_layout", "cluster_styles", "KELLY_COLORS", "GLYPHS", "LEGEND_LIMIT",
           "LABEL_LIMIT",
           "KAMADA_KAWAI_LIMIT", "draw_contraction", "draw_accordance_curves", "draw_skill_prototype",
           "explore"]
