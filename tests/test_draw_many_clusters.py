"""Drawing thousands of clusters costs about what drawing ten does: no per-cluster artists.

Before, every cluster got its own text (with a path effect), every cluster pair a boxed
label, the cluster graph was built by ``nx.quotient_graph`` (every pair of clusters
tested) and laid out by Kamada-Kawai: 3,000 singletons took minutes to draw.
"""
import matplotlib
import networkx as nx
import pytest

matplotlib.use("Agg")

import ogahc_nx as ox  # noqa: E402
from ogahc_nx.draw import LABEL_LIMIT, draw_cluster_graph, draw_partition  # noqa: E402
from ogahc_nx.draw import layout  # noqa: E402


def corridor(n):
    return ox.transition_graph([(s, d, s + d) for s in range(n) for d in (-1, 1) if 0 <= s + d < n])


def grid(w, h):
    cells = [(x, y) for x in range(w) for y in range(h)]
    return ox.transition_graph([(c, d, (c[0] + dx, c[1] + dy)) for c in cells
                                for d, (dx, dy) in enumerate(((1, 0), (-1, 0), (0, 1), (0, -1)))
                                if (c[0] + dx, c[1] + dy) in set(cells)])


@pytest.fixture
def ax():
    from matplotlib.figure import Figure

    return Figure().add_subplot()


def test_partition_beyond_the_label_limit_has_no_texts(ax):
    G = grid(20, 12)
    singletons = [{v} for v in G]
    assert len(singletons) > LABEL_LIMIT
    draw_partition(G, singletons, ax=ax)
    assert len(ax.texts) == 0
    assert len(ax.collections) <= 2 + len(ox.draw.GLYPHS)  # edges, states, one per glyph


def test_partition_up_to_the_label_limit_is_labelled(ax):
    G = corridor(60)
    draw_partition(G, [{v} for v in G], ax=ax)
    assert len(ax.texts) == 60


def test_cluster_graph_beyond_the_label_limit_has_no_texts(ax, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("nx.quotient_graph tests every pair of clusters")

    monkeypatch.setattr(nx, "quotient_graph", refuse)
    G = grid(20, 12)
    draw_cluster_graph(G, [{v} for v in G], ax=ax)
    assert len(ax.texts) == 0
    assert ax.get_title() == f"{G.number_of_nodes()} clusters, {nx.Graph(G).number_of_edges()} connected pairs"


def test_cluster_graph_is_the_quotient_graph(ax):
    G = corridor(12)
    P = [set(range(i, i + 3)) for i in range(0, 12, 3)]
    draw_cluster_graph(G, P, ax=ax)
    lines = next(c for c in ax.collections if c.get_gid() == "ogahc_nx.cluster_edges")
    Q = nx.quotient_graph(G.to_undirected(), [frozenset(c) for c in P])
    assert len(lines.get_segments()) == Q.number_of_edges() == 3
    assert sorted(t.get_text() for t in ax.texts if "states" in t.get_text()) == [
        f"{i}\n3 states" for i in range(4)]


def test_a_large_cluster_graph_is_not_laid_out_by_kamada_kawai(ax, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("Kamada-Kawai on more than KAMADA_KAWAI_LIMIT nodes")

    monkeypatch.setattr(nx, "kamada_kawai_layout", refuse)
    G = corridor(layout.KAMADA_KAWAI_LIMIT + 50)
    draw_cluster_graph(G, [{v} for v in G], ax=ax)
    draw_partition(G, [{v} for v in G], ax=ax)
