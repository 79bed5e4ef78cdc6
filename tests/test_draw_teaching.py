"""The teaching helpers of ogahc_nx.draw: cluster graphs, accordance curves, sliders."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import ogahc_nx as ox  # noqa: E402
from ogahc_nx.draw import teaching  # noqa: E402
from ogahc_nx.draw import draw_accordance_curves, draw_contraction, explore  # noqa: E402
from reference import grid_world  # noqa: E402

ROOM_A = frozenset((r, c) for r in range(3) for c in range(3))
ROOM_B = frozenset((r, c) for r in range(3) for c in range(4, 7))
DOOR = (1, 3)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture
def agg_after_merges():
    G = grid_world(ROOM_A | ROOM_B | {DOOR})
    agg = ox.Agglomeration(G)
    steps = agg.steps()
    for _ in range(len(G) - 3):
        next(steps)
    return G, agg


def test_cluster_graph_places_clusters_at_the_mean_of_their_states(agg_after_merges):
    G, agg = agg_after_merges
    H = agg.cluster_graph
    ax = draw_contraction(H, agg.members)
    (discs,) = [c for c in ax.collections if len(c.get_offsets()) == H.number_of_nodes()]
    expected = sorted(tuple(np.mean([(x, y) for x, y in agg.members(c)], axis=0)) for c in H)
    assert np.allclose(sorted(map(tuple, discs.get_offsets())), expected)
    assert ax.get_title() == "3 clusters"


def test_cluster_graph_edge_labels_are_the_masses_both_ways(agg_after_merges):
    G, agg = agg_after_merges
    H = agg.cluster_graph
    ax = draw_contraction(H, {c: agg.members(c) for c in H}, title="")
    expected = []
    for c, d in {tuple(sorted(e)) for e in H.to_undirected().edges if e[0] != e[1]}:
        a, b = agg.members(c), agg.members(d)
        expected.append(ox.connectivity_mass(G, a, b) + ox.connectivity_mass(G, b, a))
    node_texts, edge_texts = ax.texts[:H.number_of_nodes()], ax.texts[H.number_of_nodes():]
    assert sorted(int(t.get_text()) for t in node_texts) == sorted(H.nodes[c]["size"] for c in H)
    assert sorted(float(t.get_text()) for t in edge_texts) == pytest.approx(sorted(expected))
    assert ax.get_title() == ""


def test_cluster_graph_needs_grid_states():
    G = ox.transition_graph([("a", 0, "b"), ("b", 0, "a")])
    agg = ox.Agglomeration(G)
    with pytest.raises(ValueError, match="not grid coordinates"):
        draw_contraction(agg.cluster_graph, agg.members)
    with pytest.raises(ValueError, match="coords must be"):
        draw_contraction(agg.cluster_graph, agg.members, coords="ij")


def test_accordance_curves_plot_the_means_and_the_averages():
    rng = np.random.default_rng(0)
    times = [10, 20, 30, 40]
    curves = {("OGAHC", 0): rng.random((3, 4)), ("OGAHC", 5): rng.random((3, 4)),
              ("offline", 100): rng.random((3, 4))}
    fig = draw_accordance_curves(times, curves, shown=[("OGAHC", 5), ("offline", 100)])
    upper, low1, low2 = fig.axes
    lines = {line.get_label(): line for line in upper.get_lines()}
    assert set(lines) == {"OGAHC, 5", "offline, 100"}
    assert lines["OGAHC, 5"].get_ydata() == pytest.approx(curves["OGAHC", 5].mean(axis=0))
    means = [np.mean([curves["OGAHC", 0][i].mean() for i in range(3)]),
             np.mean([curves["OGAHC", 5][i].mean() for i in range(3)])]
    assert low1.get_lines()[0].get_ydata() == pytest.approx(means)
    assert [t.get_text() for t in low2.get_xticklabels()] == ["100"]


def test_accordance_curves_name_the_parameters():
    curves = {("OGAHC", 1): np.ones((2, 3)), ("offline", 500): np.zeros((2, 3))}
    fig = draw_accordance_curves([1, 2, 3], curves, parameters={"OGAHC": "rho"})
    upper, low1, low2 = fig.axes
    assert [line.get_label() for line in upper.get_lines()] == ["OGAHC, rho = 1", "offline, 500"]
    assert (low1.get_xlabel(), low2.get_xlabel()) == ("OGAHC: rho", "offline")


def test_accordance_curves_reject_a_wrong_length():
    with pytest.raises(ValueError, match=r"3 columns for 2 times"):
        draw_accordance_curves([1, 2], {("OGAHC", 0): np.zeros((2, 3))})


def test_explore_outside_a_kernel_calls_once_with_the_defaults():
    calls = []
    assert explore(lambda rho, psi: calls.append((rho, psi)) or "drawn", rho=[0, 1, 10],
                   psi=[-0.1, -0.05], defaults={"rho": 10}) == "drawn"
    assert calls == [(10, -0.1)]


def test_explore_in_a_kernel_draws_once_then_redraws_on_slider_moves(monkeypatch):
    ipywidgets = pytest.importorskip("ipywidgets")
    import IPython.display

    class Handle:
        def __init__(self, data):
            self.data = data

        def update(self, data, raw):
            self.data = data

    shown = []

    def display(obj, **kw):
        shown.append(obj)
        return Handle(obj) if kw.get("display_id") else None

    monkeypatch.setattr(teaching, "_in_kernel", lambda: True)
    monkeypatch.setattr(IPython.display, "display", display)
    calls = []
    result = explore(lambda step, psi: calls.append((step, psi)) or print("drawn", step, psi), step=range(5),
                     psi=[-0.1, -0.05], defaults={"step": 3})
    assert result is None  # displayed, not returned: a cell ending with the call shows the sliders once
    assert calls == [(3, -0.1)]  # the static first draw
    first, box = shown
    assert first == {"text/plain": "drawn 3 -0.1\n"} and isinstance(box, ipywidgets.VBox)
    step, psi, _ = box.children
    assert step.value == 3 and len(step.options) == 5
    step.value = 1
    psi.value = -0.05
    assert calls == [(3, -0.1), (1, -0.1), (1, -0.05)]
    assert len(shown) == 2


def test_explore_clears_the_first_draw_when_a_slider_moves(monkeypatch):
    pytest.importorskip("ipywidgets")
    import IPython.display

    handles, boxes = [], []

    class Handle:
        def __init__(self, data):
            self.data = data
            handles.append(self)

        def update(self, data, raw):
            self.data = data

    monkeypatch.setattr(teaching, "_in_kernel", lambda: True)
    monkeypatch.setattr(IPython.display, "display",
                        lambda obj, **kw: Handle(obj) if kw.get("display_id") else boxes.append(obj))
    explore(lambda rho: print("rho", rho), rho=[0, 1])
    assert [h.data for h in handles] == [{"text/plain": "rho 0\n"}]
    slider, _ = boxes[0].children
    slider.value = 1
    assert handles[0].data == {"text/plain": ""}  # the stale first draw above the sliders is cleared


def test_explore_checks_its_arguments():
    with pytest.raises(ValueError, match="unknown parameters"):
        explore(print, rho=[0], defaults={"psi": 0})
    with pytest.raises(ValueError, match="is not one of its values"):
        explore(print, rho=[0, 1], defaults={"rho": 2})
    with pytest.raises(ValueError, match="at least one value"):
        explore(print, rho=[])


def test_skill_prototype_panels_show_roles_termination_and_pseudo_reward():
    cells = [(r, c) for r in range(3) for c in range(7) if c != 3 or r == 1]
    G = grid_world(frozenset(cells))
    (skill,) = ox.skill_prototypes(G, [ROOM_A | {DOOR}, ROOM_B])
    axes = ox.draw.draw_skill_prototype(skill, cells, reward=-1.0)
    roles, beta, reward = (ax.get_images()[0].get_array() for ax in axes)
    assert roles.shape == (3, 7) and np.ma.is_masked(roles[0, 3])  # a wall cell stays blank
    for cell in cells:
        expected_role = 2 if cell in skill.target else 1 if cell in skill.initiation_set else 0
        assert roles[cell] == expected_role
        assert beta[cell] == skill.termination(cell)
        assert reward[cell] == skill.pseudo_reward(None, None, -1.0, cell)
    assert "draw_skill_prototype" in ox.draw.__all__ and "draw_skill_prototype" in teaching.__all__


def test_skill_prototype_colourbars_carry_no_label_next_to_a_panel():
    cells = sorted(ROOM_A | ROOM_B | {DOOR})
    (skill,) = ox.skill_prototypes(grid_world(frozenset(cells)), [ROOM_A | {DOOR}, ROOM_B])
    axes = ox.draw.draw_skill_prototype(skill, cells)
    fig = axes[0].figure
    bars = [ax for ax in fig.axes if ax not in axes]
    assert len(bars) == 2 and bars[0].get_ylabel() == ""  # the β bar sits next to panel 3
    assert [ax.get_ylabel() for ax in axes] == ["row", "", ""]


def test_skill_prototype_rejects_bad_arguments():
    (skill,) = ox.skill_prototypes(grid_world(ROOM_A | ROOM_B | {DOOR}), [ROOM_A | {DOOR}, ROOM_B])
    with pytest.raises(ValueError, match="cells is empty"):
        ox.draw.draw_skill_prototype(skill, [])
    _, axes = plt.subplots(1, 2)
    with pytest.raises(ValueError, match="three Axes"):
        ox.draw.draw_skill_prototype(skill, sorted(ROOM_A), axes=axes)
