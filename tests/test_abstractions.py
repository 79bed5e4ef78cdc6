"""Tests of ogahc_nx.abstractions: grid and k-means state abstractions, action labels, self-loops."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

import ogahc_nx as ox
from ogahc_nx.abstractions import abstract_transitions, action_abstraction

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(X=arrays(float, st.tuples(st.integers(1, 30), st.integers(1, 4)), elements=finite),
       h=st.floats(0.01, 50), o=finite)
def test_grid_cells_match_floor_division(X, h, o):
    g = ox.GridAbstraction(h, origin=o)
    cells = g.transform(X)
    reference = [[math.floor((x - o) / h) for x in row] for row in X.tolist()]
    assert cells.tolist() == reference
    assert [g(row) for row in X] == [tuple(r) for r in reference]
    # the centre of a cell lies in the cell
    for row in reference:
        assert g(g.center(row)) == tuple(row)


def test_grid_per_component_sizes_and_errors():
    g = ox.GridAbstraction([0.5, 0.01], origin=[-1.2, -0.07])
    assert g((-1.2, 0.0)) == (0, 7)
    with pytest.raises(ValueError, match="cell_size has 2 components but the observations have 3"):
        g((1.0, 2.0, 3.0))
    for bad in (0, -1, float("nan"), [1, 0]):
        with pytest.raises(ValueError, match="cell_size must be positive"):
            ox.GridAbstraction(bad)
    with pytest.raises(TypeError, match="numeric observation"):
        ox.GridAbstraction(1.0)("a string")
    with pytest.raises(ValueError, match="non-finite value in row 1"):
        ox.GridAbstraction(1.0).transform([[0.0], [np.inf]])


def blobs(rng, k=4, n=40, d=2):
    centres = rng.uniform(-10, 10, (k, d))
    return np.concatenate([c + rng.normal(0, 0.3, (n, d)) for c in centres])


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(1, 6))
def test_kmeans_transform_is_the_nearest_centre(seed, k):
    rng = np.random.default_rng(seed)
    X = blobs(rng, d=3)
    km = ox.KMeansAbstraction(k, seed=seed).fit(X)
    Y = rng.uniform(-12, 12, (50, 3))
    scaled = km.centers_ / X.std(axis=0)
    d = (((Y / X.std(axis=0))[:, None, :] - scaled[None, :, :]) ** 2).sum(axis=2)
    assert km.transform(Y).tolist() == d.argmin(axis=1).tolist()
    assert [km(y) for y in Y] == d.argmin(axis=1).tolist()
    assert np.array_equal(km.center(0), km.centers_[0])


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_kmeans_does_not_depend_on_row_order(seed):
    rng = np.random.default_rng(seed)
    X = blobs(rng)
    a = ox.KMeansAbstraction(4, seed=1).fit(X)
    b = ox.KMeansAbstraction(4, seed=1).fit(X[rng.permutation(len(X))])
    assert np.array_equal(a.centers_, b.centers_)
    assert np.array_equal(a.transform(X), b.transform(X))


def test_kmeans_finds_separated_blobs_and_reports_errors():
    rng = np.random.default_rng(0)
    X = blobs(rng, k=3, n=30)
    labels = ox.KMeansAbstraction(3, seed=0).fit(X).transform(X)
    assert sorted(np.bincount(labels).tolist()) == [30, 30, 30]
    assert all(len(set(labels[i:i + 30].tolist())) == 1 for i in (0, 30, 60))
    with pytest.raises(ValueError, match="not fitted"):
        ox.KMeansAbstraction(3).transform(X)
    with pytest.raises(ValueError, match="only 2 distinct"):
        ox.KMeansAbstraction(3).fit([[0.0], [1.0], [1.0]])
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="n_states must be a positive int"):
            ox.KMeansAbstraction(bad)


def test_action_abstractions():
    assert action_abstraction("none")(np.array([0.3, -2.0])) == 0
    assert action_abstraction("sign")(np.array([0.3, -2.0, 0.0])) == (1, -1, 0)
    assert action_abstraction("grid", cell_size=0.5)(np.array([0.3, -0.2])) == (0, -1)
    auto = action_abstraction("auto")
    assert [auto(np.int64(3)), auto("up"), auto(np.array([1, 2])), auto(np.float32(0.1))] == [
        3, "up", (1, 2), 0]
    with pytest.raises(ValueError, match="needs cell_size"):
        action_abstraction("grid")
    with pytest.raises(ValueError, match="must be one of"):
        action_abstraction("round")


def test_abstract_transitions_drops_self_loops_only_with_an_abstraction():
    raw = [((0.1, 0.1), np.array([0.5, 0.0]), (0.2, 0.1)),
           ((0.2, 0.1), np.array([0.5, 0.0]), (1.1, 0.1))]
    g = ox.GridAbstraction(1.0)
    assert abstract_transitions(raw, abstraction=g) == [((0, 0), 0, (1, 0))]
    assert abstract_transitions(raw, abstraction=g, self_loops="keep") == [
        ((0, 0), 0, (0, 0)), ((0, 0), 0, (1, 0))]
    assert abstract_transitions([(1, "a", 1), (1, "b", 2)]) == [(1, "a", 1), (1, "b", 2)]
    assert abstract_transitions(raw, abstraction=g, actions="sign")[0][1] == (1, 0)
    with pytest.raises(ValueError, match="self_loops must be one of"):
        abstract_transitions(raw, self_loops="remove")


def test_abstract_transitions_fits_an_unfitted_kmeans_on_all_observations():
    rng = np.random.default_rng(0)
    X = blobs(rng, k=2, n=20)
    raw = [(X[i], 0, X[i + 1]) for i in range(len(X) - 1)]
    km = ox.KMeansAbstraction(2, seed=0)
    out = abstract_transitions(raw, abstraction=km)
    assert km.centers_ is not None
    assert out == [(s, 0, t) for s, t in zip(km.transform(X[:-1]).tolist(), km.transform(X[1:]).tolist())
                   if s != t]


def test_importing_the_package_imports_no_optional_dependency():
    import subprocess
    import sys

    code = ("import sys, ogahc_nx as ox; ox.GridAbstraction, ox.KMeansAbstraction, ox.read_minari; "
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'gymnasium', 'minari', 'pandas'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_read_transitions_with_an_abstraction_equals_abstracting_the_rows(tmp_path):
    import csv

    from ogahc_nx.envs import ContinuousRooms

    ep = ContinuousRooms(step=0.02).random_walk(3000, seed=4)
    obs = ep["observations"]
    path = tmp_path / "walk.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x", "y", "action", "next_x", "next_y"])
        for t in range(3000):
            w.writerow([repr(float(obs[t, 0])), repr(float(obs[t, 1])), float(ep["actions"][t, 0]),
                        repr(float(obs[t + 1, 0])), repr(float(obs[t + 1, 1]))])
    grid = ox.GridAbstraction(0.1)
    G = ox.read_transitions(path, state=["x", "y"], next_state=["next_x", "next_y"], abstraction=grid)
    raw = [(obs[t], ep["actions"][t, 0], obs[t + 1]) for t in range(3000)]
    H = ox.transition_graph(abstract_transitions(raw, abstraction=grid))
    def counts(K):
        return {(s, t): dict(ac) for s, t, ac in K.edges(data="action_counts")}
    assert counts(G) == counts(H) and G.graph["actions"] == {0}


@pytest.mark.parametrize("h, o, x", [
    (1.0, 0.0, 1e20),  # cell -9223372036854775808 for both signs, with a NumPy warning
    (1e-320, 0.0, 0.5),  # the quotient overflows to inf
    (1.0, 1e17, 3.0),  # x - origin rounds: every small x fell into one cell
    (1.0, 0.0, -(2.0**53)),
])
def test_grid_cells_beyond_exact_numbering_are_refused(h, o, x):
    g = ox.GridAbstraction(h, origin=o)
    with pytest.raises(ValueError, match=r"row 1 of X \(\[.*\]\): component 0 = .* beyond the "
                       r"2\*\*53 cells"):
        g.transform([[o], [x]])
    with pytest.raises(ValueError, match="the observation .*component 0"):
        g((x,))
    G = ox.GridAbstraction(1.0)
    assert G.transform([[2.0**53 - 1], [-(2.0**53) + 1]]).tolist() == [[2**53 - 1], [-(2**53) + 1]]


def test_grid_range_errors_name_the_transition():
    raw = [((0.0,), 0, (1.0,)), ((1.0,), 0, (1e20,))]
    with pytest.raises(ValueError, match=r"^transition 1, its next state \(\[1e\+20\]\)"):
        abstract_transitions(raw, abstraction=ox.GridAbstraction(1.0))


def test_cli_grid_out_of_range_is_one_line_exit_2(tmp_path, capsys):
    from cli_helpers import run_cli

    path = tmp_path / "far.csv"
    path.write_text("x,action,next_x\n1e20,0,-1e20\n-1e20,0,1e20\n")
    code, _, err = run_cli(["analyse", str(path), "--state", "x", "--next-state", "next_x",
                            "--cell-size", "1", "--out", str(tmp_path / "o"), "--no-plot"], capsys)
    assert code == 2 and err.count("\n") == 1 and "transition 0, its state ([1e+20])" in err, err


@pytest.mark.parametrize("abstraction", [None, lambda x: float(x[0])])
def test_arrays_with_the_same_bytes_keep_their_own_states(abstraction):
    # int64 1 and float64 5e-324 (the smallest subnormal) are the same eight bytes
    a, b = np.array([1]), np.array([5e-324])
    out = abstract_transitions([(a, 0, b), (b, 0, a)], abstraction=abstraction, self_loops="keep")
    s, t = ((1,), (5e-324,)) if abstraction is None else (1.0, 5e-324)
    assert out == [(s, 0, t), (t, 0, s)]
