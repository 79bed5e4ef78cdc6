from io import BytesIO
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402

import ogahc_nx as ox  # noqa: E402
from ogahc_nx.draw import draw_dendrogram, draw_online, draw_partition, grid_positions  # noqa: E402
from reference import grid_world  # noqa: E402

@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


DOOR = (2, 5)
ROOM_A = frozenset((r, c) for r in range(5) for c in range(5))
ROOM_B = frozenset((r, c) for r in range(5) for c in range(6, 11))
THREE = [ROOM_B, frozenset([DOOR]), ROOM_A]


@pytest.fixture
def two_rooms():
    return grid_world(ROOM_A | ROOM_B | {DOOR})


def collection(ax, gid):
    found = [c for c in ax.collections if c.get_gid() == gid]
    assert len(found) <= 1
    return found[0] if found else None


def render(fig):
    buf = BytesIO()
    fig.savefig(buf, format="png", dpi=60)
    buf.seek(0)
    return mpimg.imread(buf)[..., :3]


def has_colour(img, rgb, tol=2.5 / 255):
    return bool((np.abs(img - np.asarray(rgb)) <= tol).all(axis=-1).any())


def test_draw_partition_colours_rings_and_stars(two_rooms):
    maxima = [((2, 4), 0.5), ((2, 6), 0.5)]
    ax = draw_partition(two_rooms, THREE, coords="rowcol", betweenness=maxima)
    states = collection(ax, "ogahc_nx.states")
    face = states.get_facecolors()
    assert len(face) == len(two_rooms)
    colours = {tuple(np.round(c[:3], 6)) for c in face}
    assert len(colours) == 3
    # boundary states {(2, 4), DOOR, (2, 6)} have a black ring, others none
    rings = states.get_edgecolors()[:, 3] > 0
    assert rings.sum() == 3
    stars = collection(ax, "ogahc_nx.betweenness")
    assert sorted(map(tuple, stars.get_offsets())) == [(4.0, 2.0), (6.0, 2.0)]
    # every cluster colour is really painted, the figure is not blank
    img = render(ax.figure)
    assert img.std() > 0.05
    for c in colours:
        assert has_colour(img, c)
    assert ax.get_xlabel() == "column" and ax.get_ylabel() == "row"
    assert ax.yaxis_inverted()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    # clusters in the numeric order of their indices (not of their first states)
    assert labels == ["cluster 0", "cluster 1", "cluster 2", "boundary state",
                      "betweenness maximum"]
    assert ax.get_title() == "3 clusters, 3 boundary states\n2 betweenness maxima"


def test_colours_do_not_depend_on_partition_order(two_rooms):
    def colour_of(ax):
        states = collection(ax, "ogahc_nx.states")
        offsets = [tuple(o) for o in states.get_offsets()]
        return {o: tuple(f) for o, f in zip(offsets, states.get_facecolors())}

    a = colour_of(draw_partition(two_rooms, THREE))
    b = colour_of(draw_partition(two_rooms, THREE[::-1]))
    assert a == b
    # default palette is tab10 in order: the cluster holding the smallest state first
    assert a[(0.0, 0.0)][:3] == pytest.approx(to_rgb("tab:blue"))


def test_grid_positions_and_coords(two_rooms):
    ax = draw_partition(two_rooms, THREE)
    offsets = {tuple(o) for o in collection(ax, "ogahc_nx.states").get_offsets()}
    assert offsets == {(float(r), float(c)) for r, c in two_rooms}
    assert ax.get_xlabel() == "x" and not ax.yaxis_inverted()
    assert grid_positions([(0, 1)], "rowcol") == {(0, 1): (1, 0)}
    assert grid_positions([(0, 1, 2)]) is None and grid_positions([(0, "a")]) is None


def test_edges_follow_weights():
    moves = [(0, "a", 1)] * 9 + [(1, "a", 0)] + [(1, "b", 2), (2, "b", 1)]
    G = ox.transition_graph(moves)
    pos = {0: (0, 0), 1: (1, 0), 2: (2, 0)}
    ax = draw_partition(G, [{0, 1}, {2}], pos=pos, weights="on_policy")
    lines = collection(ax, "ogahc_nx.edges")
    width = {tuple(sorted(np.asarray(seg)[:, 0])): w
             for seg, w in zip(lines.get_segments(), lines.get_linewidths())}
    assert set(width) == {(0.0, 1.0), (1.0, 2.0)}  # undirected: one line per pair
    assert width[0.0, 1.0] > width[1.0, 2.0]  # 10 observed transitions against 2
    ax = draw_partition(G, [{0, 1}, {2}], pos=pos, weights=None)
    assert len(set(collection(ax, "ogahc_nx.edges").get_linewidths())) == 1


def test_layout_for_non_grid_states_and_callables():
    G = ox.transition_graph([("a", 0, "b"), ("b", 0, "c"), ("c", 0, "a"), ("c", 1, "d")])
    ax = draw_partition(G, [{"a", "b", "c"}], legend=True)
    assert not ax.axison
    assert len(collection(ax, "ogahc_nx.states").get_offsets()) == 4
    assert "unclustered" in [t.get_text() for t in ax.get_legend().get_texts()]
    ax = draw_partition(G, [{"a"}, {"b"}, {"c", "d"}], pos=nx.circular_layout)
    expected = nx.circular_layout(G.to_undirected())
    got = collection(ax, "ogahc_nx.states").get_offsets()
    assert np.allclose(got[0], expected["a"])
    fig, ax2 = plt.subplots()
    assert draw_partition(G, [{"a"}], ax=ax2, title="") is ax2 and ax2.get_title() == ""


def test_many_clusters_get_distinct_styles_and_direct_labels():
    G = grid_world([(0, c) for c in range(25)])
    part = [{(0, c)} for c in range(25)]
    ax = draw_partition(G, part)
    face = [tuple(c) for c in collection(ax, "ogahc_nx.states").get_facecolors()]
    glyphs = {tuple(xy) for c in ax.collections if c.get_gid() == "ogahc_nx.glyphs"
              for xy in c.get_offsets()}
    styles = {(f, (0.0, float(c)) in glyphs) for f, c in zip(face, range(25))}
    assert len(styles) == 25  # 19 colours, then colours again with a glyph
    assert len(glyphs) == 25 - len(ox.draw.KELLY_COLORS)
    assert all(face[c] != face[c + 1] for c in range(24))  # neighbouring clusters differ
    # more clusters than the legend lists: every cluster is labelled on the drawing
    assert sorted(int(t.get_text()) for t in ax.texts) == list(range(25))
    assert not any(t.get_text().startswith("cluster") for t in ax.get_legend().get_texts())
    face = collection(draw_partition(G, part[:3], cmap="Set2"), "ogahc_nx.states").get_facecolors()
    assert {tuple(np.round(c[:3], 4)) for c in face[:3]} == {
        tuple(np.round(to_rgb(c), 4)) for c in matplotlib.colormaps["Set2"].colors[:3]
    }


def test_legend_lists_up_to_twenty_clusters_with_their_glyphs():
    G = grid_world([(0, c) for c in range(20)])
    ax = draw_partition(G, [{(0, c)} for c in range(20)])
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [t for t in texts if t.startswith("cluster")] == [f"cluster {i}" for i in range(20)]
    assert list(ax.texts) == []  # no direct labels when the legend lists every cluster


def test_terminal_states_are_marked(two_rooms):
    ax = draw_partition(two_rooms, THREE, terminal_states={(0, 0), (4, 10)}, coords="rowcol")
    marks = collection(ax, "ogahc_nx.terminal")
    assert sorted(map(tuple, marks.get_offsets())) == [(0.0, 0.0), (10.0, 4.0)]
    assert "terminal state" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert collection(draw_partition(two_rooms, THREE), "ogahc_nx.terminal") is None


def test_abstract_states_are_drawn_at_their_centres():
    grid = ox.GridAbstraction(0.5, origin=-1.0)
    G = ox.transition_graph([((0, 0), 0, (1, 0)), ((1, 0), 0, (1, 1)), ((1, 1), 0, (0, 0))])
    ax = draw_partition(G, [{(0, 0), (1, 0)}, {(1, 1)}], abstraction=grid)
    got = {tuple(xy) for xy in collection(ax, "ogahc_nx.states").get_offsets()}
    assert got == {tuple(grid.center(s)) for s in G}
    assert ax.get_xlabel() == "observation component 0"
    with pytest.raises(TypeError, match="center"):
        draw_partition(G, [set(G)], abstraction=lambda s: s)


def test_marker_size_and_edge_width_shrink_as_the_graph_grows():
    def drawn(n):
        cells = [(x, 0) for x in range(n)]
        G = grid_world(cells)
        G = nx.relabel_nodes(G, {c: str(c) for c in G})  # not grid states: a layout
        ax = draw_partition(G, [set(G)])
        return (collection(ax, "ogahc_nx.states").get_sizes()[0],
                max(collection(ax, "ogahc_nx.edges").get_linewidths()))
    (s_small, w_small), (s_big, w_big) = drawn(10), drawn(600)
    assert s_big < s_small and w_big < w_small


def test_cluster_graph_sizes_widths_and_labels(two_rooms):
    from ogahc_nx.draw import draw_cluster_graph

    part = [ROOM_A, ROOM_B, frozenset([DOOR])]
    ax = draw_cluster_graph(two_rooms, part, coords="rowcol")
    nodes = collection(ax, "ogahc_nx.clusters")
    sizes = nodes.get_sizes()
    assert sizes[0] == sizes[1] > sizes[2]  # area grows with |A|: 25, 25, 1
    # each cluster sits at its most central state (position (col, row))
    assert [tuple(p) for p in nodes.get_offsets()] == [(2.0, 2.0), (8.0, 2.0), (5.0, 2.0)]
    lines = collection(ax, "ogahc_nx.cluster_edges")
    assert len(lines.get_segments()) == 2  # A-door and door-B; A and B never touch
    w = ox.edge_weights(two_rooms, "off_policy")
    masses = [ox.connectivity_mass(two_rooms, a, b, weights=w) + ox.connectivity_mass(two_rooms, b, a, weights=w)
              for a, b in ((ROOM_A, {DOOR}), (ROOM_B, {DOOR}))]
    labels = sorted(t.get_text() for t in ax.texts if t.get_text().startswith("c "))
    pairs = ox.bottlenecks(two_rooms, part)
    assert labels == sorted(f"c {m:.2g}\n{len(pairs[k])} boundary" for m, k in zip(masses, [(0, 2), (1, 2)]))
    assert ax.get_title() == "3 clusters, 2 connected pairs"


def test_cluster_graph_without_positions_separates_components():
    from ogahc_nx.draw import draw_cluster_graph

    G = ox.transition_graph([("a", 0, "b"), ("b", 0, "a"), ("c", 0, "d"), ("d", 0, "c")])
    ax = draw_cluster_graph(G, [{"a"}, {"b"}, {"c"}, {"d"}])
    xy = collection(ax, "ogahc_nx.clusters").get_offsets()
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    assert d[0, 1] < d[0, 2] and d[2, 3] < d[1, 3]  # joined clusters are closer
    assert len(collection(ax, "ogahc_nx.cluster_edges").get_segments()) == 2


def test_draw_partition_bad_arguments(two_rooms):
    with pytest.raises(nx.NetworkXError, match="not in G"):
        draw_partition(two_rooms, [ROOM_A | {(9, 9)}])
    with pytest.raises(ValueError, match="coords"):
        draw_partition(two_rooms, THREE, coords="yx")
    with pytest.raises(ValueError, match="pos has no position"):
        draw_partition(two_rooms, THREE, pos={(0, 0): (0, 0)})
    with pytest.raises(TypeError, match="pos"):
        draw_partition(two_rooms, THREE, pos="grid")
    with pytest.raises(ValueError, match="cmap"):
        draw_partition(two_rooms, THREE, cmap="no-such-map")
    with pytest.raises(ValueError, match="weight scheme"):
        draw_partition(two_rooms, THREE, weights="heavy")
    with pytest.raises(ValueError, match="betweenness"):
        draw_partition(two_rooms, THREE, betweenness={(9, 9): 1.0})
    with pytest.raises(TypeError, match="networkx graph"):
        draw_partition({1: 2}, [{1}])


def test_draw_online_shares_positions(two_rooms):
    rec = SimpleNamespace
    history = [
        rec(n_transitions=100, partition=[ROOM_A], seconds=0.01),
        rec(n_transitions=200, partition=[ROOM_A, {DOOR}], seconds=0.02),
        rec(n_transitions=300, partition=[ROOM_A, {DOOR}, ROOM_B], seconds=0.03),
        rec(n_transitions=400, partition=[ROOM_A | {DOOR}, ROOM_B], seconds=0.04),
    ]
    fig = draw_online(history, two_rooms, max_panels=3, coords="rowcol", show_seconds=False)
    assert len(fig.axes) == 3
    assert [ax.get_title() for ax in fig.axes] == [
        "100 transitions, 1 cluster", "300 transitions, 3 clusters", "400 transitions, 2 clusters"
    ]
    offsets = [collection(ax, "ogahc_nx.states").get_offsets() for ax in fig.axes]
    assert all(np.array_equal(offsets[0], o) for o in offsets)
    counts = [len({tuple(c) for c in collection(ax, "ogahc_nx.states").get_facecolors()})
              for ax in fig.axes]
    assert counts == [2, 3, 2]  # the first panel: one cluster plus "not yet clustered"
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "not yet clustered", "boundary state"
    ]
    assert render(fig).std() > 0.05


def test_draw_online_bad_history():
    with pytest.raises(ValueError, match="empty"):
        draw_online([])
    with pytest.raises(TypeError, match="partition"):
        draw_online([SimpleNamespace(n_transitions=1)])
    with pytest.raises(ValueError, match="max_panels"):
        draw_online([SimpleNamespace(partition=[{1}])], max_panels=0)
    fig = draw_online(SimpleNamespace(history=[{"partition": [{1, 2}], "n_transitions": 5}]))
    assert fig.axes[0].get_title() == "5 transitions, 1 cluster"


Z_INF = np.array([[0, 1, 1.0, 2], [2, 3, 2.0, 2], [4, 5, np.inf, 4]])


def test_dendrogram_inf_level_and_cut():
    hierarchy = SimpleNamespace(Z=Z_INF, leaves=["a", "b", "c", "d"])
    ax = draw_dendrogram(hierarchy, cut=1.5)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["a", "b", "c", "d"]
    inf_links = collection(ax, "ogahc_nx.inf_links")
    ys = np.concatenate([np.asarray(s)[:, 1] for s in inf_links.get_segments()])
    assert ys.max() == pytest.approx(2.3)  # 15% above the largest finite height
    assert ax.get_yticklabels()[-1].get_text() == "∞"
    assert [line.get_ydata()[0] for line in ax.get_lines()] == [1.5]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "joined at ∞ (not connected)", "cut at 1.5"
    ]
    assert ax.get_ylabel() == "merge height"
    assert render(ax.figure).std() > 0.02


def test_dendrogram_from_linkage_matrix_method():
    hierarchy = SimpleNamespace(linkage_matrix=lambda: Z_INF, leaves=[(0, 0), (0, 1), 2, 3])
    ax = draw_dendrogram(hierarchy)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["(0, 0)", "(0, 1)", "2", "3"]
    assert ax.get_title() == "Dendrogram (4 leaves)"


def test_dendrogram_finite_without_labels():
    rng = np.random.default_rng(0)
    from scipy.cluster.hierarchy import linkage

    Z = linkage(rng.normal(size=(100, 2)), "average")
    ax = draw_dendrogram(Z, title="")
    assert ax.get_xticks().size == 0  # more than 80 leaves: no labels by default
    assert collection(ax, "ogahc_nx.inf_links") is None
    assert ax.get_legend() is None and ax.get_title() == ""


@pytest.mark.parametrize(
    "Z, kwargs, match",
    [
        (np.zeros((2, 3)), {}, "shape"),
        (np.array([[0, 1, np.nan, 2]]), {}, "NaN"),
        (np.array([[0, 1, -1.0, 2]]), {}, "negative"),
        (np.array([[0, 5, 1.0, 2]]), {}, "does not exist"),
        (np.array([[0, 1, 1.0, 2], [0, 2, 1.0, 2]]), {}, "already merged"),
        ("abc", {}, "numeric"),
        (Z_INF, {"labels": ["a"]}, "labels"),
        (Z_INF, {"cut": -1}, "cut"),
    ],
)
def test_dendrogram_bad_arguments(Z, kwargs, match):
    with pytest.raises(ValueError, match=match):
        draw_dendrogram(Z, **kwargs)


def test_terminal_states_are_no_boundary_when_ringing(two_rooms):
    # the door is terminal: entering it from either room is no crossing
    ax = draw_partition(two_rooms, [ROOM_A, ROOM_B | {DOOR}], terminal_states={DOOR}, coords="rowcol")
    rings = collection(ax, "ogahc_nx.states").get_edgecolors()[:, 3]
    assert rings.sum() == 0
    ax = draw_partition(two_rooms, [ROOM_A, ROOM_B | {DOOR}], coords="rowcol")
    assert collection(ax, "ogahc_nx.states").get_edgecolors()[:, 3].sum() == 2  # (2, 4) and the door


def test_cluster_graph_leaves_terminal_transitions_out(two_rooms):
    from ogahc_nx.draw import draw_cluster_graph

    ax = draw_cluster_graph(two_rooms, [ROOM_A, ROOM_B | {DOOR}], terminal_states={DOOR})
    assert collection(ax, "ogahc_nx.cluster_edges") is None  # the rooms meet only at the door
    assert ax.get_title() == "2 clusters, 0 connected pairs"
