"""Pictures of graphs without positions: --grid-shape, the cluster-first layout, legends."""
import random

import matplotlib

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import ogahc_nx as ox  # noqa: E402
from ogahc_nx.analysis import analyse_transitions  # noqa: E402
from ogahc_nx.analysis.plots import PLOT_DPI, plot_partition  # noqa: E402
from ogahc_nx.draw import cluster_layout, draw_partition, grid_shape_cells  # noqa: E402
from ogahc_nx.errors import ParameterError  # noqa: E402

from cli_helpers import read_csv, run_cli  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def _states_offsets(ax):
    (states,) = [c for c in ax.collections if c.get_gid() == "ogahc_nx.states"]
    return states.get_offsets()


@pytest.fixture
def saved_figures(monkeypatch):
    """The figures that plot_partition saves, kept for inspection."""
    figures = []
    save = Figure.savefig

    def keep(self, *args, **kwargs):
        figures.append(self)
        return save(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    return figures


def _corridor_log(path, n):
    """A CSV of moves left and right along the integer states 0 .. n-1."""
    rows = ["state,action,next_state"]
    rows += [f"{s},{d},{s + d}" for s in range(n) for d in (-1, 1) if 0 <= s + d < n] * 3
    path.write_text("\n".join(rows) + "\n")
    return path


def test_grid_shape_cells_are_row_major():
    cells = grid_shape_cells(range(12), (3, 4))
    assert cells == {s: (s // 4, s % 4) for s in range(12)}
    assert cells[7] == (1, 3) and cells[11] == (2, 3)
    assert grid_shape_cells([np.int64(5)], (2, 3)) == {5: (1, 2)}


@pytest.mark.parametrize("state, shape, words", [
    (12, (3, 4), "state 12 is outside the grid (states 0 to 11)"),
    (-1, (3, 4), "state -1 is outside"),
    ("a", (3, 4), "state 'a' is not an integer"),
    (0, (0, 4), "two positive integers"),
])
def test_grid_shape_cells_refuses_states_outside(state, shape, words):
    with pytest.raises(ParameterError, match=words.replace("(", r"\(").replace(")", r"\)")):
        grid_shape_cells([0, state], shape)


def test_cli_grid_shape_draws_state_s_at_row_s_div_cols(tmp_path, capsys, saved_figures):
    log = _corridor_log(tmp_path / "corridor.csv", 12)
    code, _, err = run_cli(["analyse", str(log), "--grid-shape", "3", "4", "--n-clusters", "2",
                            "--out", str(tmp_path / "out")], capsys)
    assert code == 0, err
    rows = read_csv(tmp_path / "out" / "partition.csv")
    assert {int(r["state"]): (int(r["row"]), int(r["col"])) for r in rows} == {
        s: (s // 4, s % 4) for s in range(12)}
    # the picture draws them there: x = column, y = row (row 0 at the top)
    (ax,) = [a for f in saved_figures for a in f.axes
             if any(c.get_gid() == "ogahc_nx.states" for c in a.collections)]
    xy = sorted(map(tuple, _states_offsets(ax).tolist()))
    assert xy == sorted((float(s % 4), float(s // 4)) for s in range(12))
    assert ax.yaxis_inverted() and ax.get_xlabel() == "column"


def test_cli_grid_shape_state_outside_is_one_line(tmp_path, capsys):
    log = _corridor_log(tmp_path / "corridor.csv", 12)
    code, out, err = run_cli(["analyse", str(log), "--grid-shape", "2", "5",
                              "--out", str(tmp_path / "out")], capsys)
    assert code == 2
    line = err.strip()
    assert "\n" not in line and "Traceback" not in line
    assert "grid shape 2 x 5: state 10 is outside the grid (states 0 to 9)" in line


def test_two_component_states_from_a_file_are_drawn_where_they_are(saved_figures, tmp_path):
    path = tmp_path / "xy.csv"
    cells = [(x, y) for x in range(5) for y in range(2)]
    rows = ["x,y,action,next_x,next_y"] + [
        f"{x},{y},{d},{x + d},{y}" for x, y in cells for d in (-1, 1) if 0 <= x + d < 5]
    path.write_text("\n".join(rows) + "\n")
    G = ox.read_transitions(path, state=["x", "y"], next_state=["next_x", "next_y"])
    plot_partition(analyse_transitions(G, n_clusters=2), tmp_path / "p.png", None)
    xy = sorted(map(tuple, _states_offsets(saved_figures[0].axes[0]).tolist()))
    assert xy == sorted((float(x), float(y)) for x, y in cells)


def _cliques(k=5, size=8):
    """k cliques of ``size`` states joined in a ring by one edge each, as a DiGraph."""
    G = nx.DiGraph()
    for c in range(k):
        for i in range(size):
            for j in range(size):
                if i != j:
                    G.add_edge(f"c{c}s{i}", f"c{c}s{j}")
        a, b = f"c{c}s0", f"c{(c + 1) % k}s1"
        G.add_edge(a, b)
        G.add_edge(b, a)
    clusters = [{f"c{c}s{i}" for i in range(size)} for c in range(k)]
    return G, clusters


def test_cluster_layout_keeps_each_cluster_around_its_own_centre():
    G, clusters = _cliques()
    pos = cluster_layout(G, clusters)
    assert set(pos) == set(G)
    centres = [np.mean([pos[v] for v in c], axis=0) for c in clusters]
    for i, c in enumerate(clusters):
        for v in c:
            d = [np.linalg.norm(np.asarray(pos[v]) - m) for m in centres]
            assert int(np.argmin(d)) == i, (v, d)


def test_cluster_layout_does_not_depend_on_insertion_order():
    G, clusters = _cliques()
    edges = list(G.edges())
    random.Random(1).shuffle(edges)
    H = nx.DiGraph(edges)
    first = cluster_layout(G, clusters)
    again = cluster_layout(H, list(reversed([set(reversed(sorted(c))) for c in clusters])))
    assert all(np.allclose(first[v], again[v]) for v in G)


def test_draw_partition_lays_out_by_clusters_without_positions():
    G, clusters = _cliques()
    ax = draw_partition(G, clusters)
    drawn = sorted(map(tuple, _states_offsets(ax).tolist()))
    pos = cluster_layout(G, clusters, weights=ox.edge_weights(G, "off_policy"))
    assert np.allclose(drawn, sorted(pos.values()))


def test_legend_lists_clusters_in_numeric_order():
    G, clusters = _cliques(k=4)
    # cluster 0 holds the states that come last in canonical order
    ax = draw_partition(G, list(reversed(clusters)))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:4] == ["cluster 0", "cluster 1", "cluster 2", "cluster 3"]


def test_partition_png_has_the_configured_size(tmp_path):
    G, clusters = _cliques(size=6)
    moves = [(u, 0, v) for u, v in G.edges()]
    path = tmp_path / "partition.png"
    plot_partition(analyse_transitions(moves, n_clusters=5), path, "cliques")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    height, width = mpimg.imread(path).shape[:2]
    # 8.5 x 7 inches at PLOT_DPI, cut by bbox_inches="tight" to what is drawn
    assert 0.75 * 8.5 * PLOT_DPI <= width <= 1.1 * 8.5 * PLOT_DPI
    assert 0.75 * 7.0 * PLOT_DPI <= height <= 1.1 * 7.0 * PLOT_DPI
    assert path.stat().st_size < 200_000
