from collections import Counter

import networkx as nx
import numpy as np
import pytest

from ogahc_nx.lgp import LocalGraphPartitioning, local_transition_graph, ncut_bisection

DOOR = (2, 5)


def two_rooms(width=5):
    """Two width x width grid rooms side by side, joined through the door cell DOOR."""
    G = nx.grid_2d_graph(width, 2 * width + 1)
    G.remove_nodes_from([(r, width) for r in range(width) if (r, width) != DOOR])
    return G


def random_walk(G, n, seed):
    rng = np.random.default_rng(seed)
    nodes = sorted(G)
    s = nodes[0]
    path = [s]
    for _ in range(n):
        nbrs = sorted(G[s]) + [s]  # a wall bump now and then
        s = nbrs[rng.integers(len(nbrs))]
        path.append(s)
    return path


def test_bisection_finds_the_door():
    G = two_rooms()
    A, B, ncut = ncut_bisection(G, weight=None)
    left = {v for v in G if v[1] < 5}
    right = {v for v in G if v[1] > 5}
    assert (left <= A and right <= B) or (left <= B and right <= A)
    assert A | B == set(G) and not A & B
    assert DOOR in A | B
    assert ncut < 0.075


def test_bisection_of_counted_walk():
    path = random_walk(two_rooms(), 3000, 0)
    G = local_transition_graph([(s, 0, t) for s, t in zip(path, path[1:])])
    A, B, ncut = ncut_bisection(G)
    side = {v[1] < 5 for v in A if v != DOOR}
    assert len(side) == 1  # A lies in one room (plus perhaps the door)
    assert ncut < 0.075


def test_bisection_disconnected_and_errors():
    G = nx.Graph([(0, 1), (1, 2), (3, 4)])
    A, B, ncut = ncut_bisection(G)
    assert (A, B, ncut) == ({0, 1, 2}, {3, 4}, 0.0)
    with pytest.raises(ValueError, match="at least two nodes"):
        ncut_bisection(nx.Graph([(0, 0)]))
    with pytest.raises(TypeError, match="networkx graph"):
        ncut_bisection([(0, 1)])
    H = nx.DiGraph()
    H.add_edge(0, 1, weight=-1)
    with pytest.raises(ValueError, match="non-negative"):
        ncut_bisection(H)


def test_lgp_subgoals_at_the_door():
    G = two_rooms()
    path = random_walk(G, 6000, 1)
    lgp = LocalGraphPartitioning(t_o=3, t_p=0.2, h=1000, update_frequency=250, l_o=20)
    for s, t in zip(path, path[1:]):
        lgp.observe(s, 0, t)
    assert lgp.n_windows == 24 and lgp.n_accepted > 0
    assert DOOR in lgp.subgoals
    for g in lgp.subgoals:  # only the door and its neighbours
        assert abs(g[0] - DOOR[0]) + abs(g[1] - DOOR[1]) <= 1
    for g, initiation in lgp.subgoals.items():
        assert initiation and g not in initiation
    ratio = lgp.hits[DOOR] / lgp.seen[DOOR]
    assert ratio >= 0.2


def test_lgp_thresholds():
    """t_o above the number of visits of any state: nothing can become a subgoal."""
    path = random_walk(two_rooms(), 2000, 2)
    most = max(Counter(path[:-1]).values())
    lgp = LocalGraphPartitioning(t_o=most + 1, h=1000, update_frequency=250)
    for s, t in zip(path, path[1:]):
        lgp.observe(s, 0, t)
    assert lgp.n_windows == 8 and lgp.n_accepted > 0 and lgp.subgoals == {}


def test_t_o_counts_visits_not_local_graphs():
    """A door with V visits by the first update is a subgoal for t_o = V, not for V + 1."""
    path = random_walk(two_rooms(), 1000, 3)
    steps = list(zip(path, path[1:]))
    visits = Counter(path[:-1])
    for t_o, expected in ((visits[DOOR], True), (visits[DOOR] + 1, False)):
        lgp = LocalGraphPartitioning(t_o=t_o, h=1000, update_frequency=1000)
        for s, t in steps:
            lgp.observe(s, 0, t)
        assert lgp.n_windows == 1 and lgp.n_accepted == 1 and lgp.seen[DOOR] == 1
        assert lgp.visits == dict(visits)
        assert (DOOR in lgp.subgoals) is expected
    # the state an episode ends in is visited on arrival
    lgp = LocalGraphPartitioning()
    lgp.observe(0, 0, 1, True)
    lgp.observe(2, 0, 1, False)
    assert lgp.visits == {0: 1, 1: 1, 2: 1}


def test_initiation_set_of_a_hand_built_two_room_graph():
    """Two 3-cliques joined by the door edge 2-3: each door end's set is the other room."""
    left = [0, 1, 2, 0, 2, 1] * 20
    right = [3, 4, 5, 3, 5, 4] * 20
    path = left + [0, 2] + right + [3, 2]
    lgp = LocalGraphPartitioning(t_o=1, h=len(path) - 1, update_frequency=len(path) - 1, l_o=3)
    for s, t in zip(path, path[1:]):
        lgp.observe(s, 0, t)
    assert lgp.n_accepted == 1
    assert lgp.subgoals == {2: {3, 4, 5}, 3: {0, 1, 2}}
    # an option lag of 2 keeps only the states one step from the door
    lgp = LocalGraphPartitioning(t_o=1, h=len(path) - 1, update_frequency=len(path) - 1, l_o=2)
    for s, t in zip(path, path[1:]):
        lgp.observe(s, 0, t)
    assert lgp.subgoals == {2: {3}, 3: {2}}


def _lcut_reference(steps, *, t_o, t_p, psi, l_o, h, update_frequency):
    """L-Cut transcribed with networkx: subgoals and their initiation sets."""
    window, subgoals, seen, hits, visits, reach = [], {}, Counter(), Counter(), Counter(), {}
    for n, (s, t, done) in enumerate(steps, start=1):
        window = (window + [(s, 0, t)])[-h:]
        visits[s] += 1
        if done:
            visits[t] += 1
        if n % update_frequency:
            continue
        G = local_transition_graph(window)
        G = G.subgraph(max(nx.weakly_connected_components(G), key=len)).copy()
        seen.update(list(G))
        if len(G) >= 2:
            A, B, ncut = ncut_bisection(G)
            if -ncut > psi:  # the package's sign: psi <= 0
                hit = {v for u, w in G.edges for v in (u, w) if (u in A) != (w in A)}
                for v in hit:
                    hits[v] += 1
                    if v in subgoals:
                        continue
                    other = B if v in A else A
                    near = nx.single_target_shortest_path_length(G, v)
                    reach.setdefault(v, set()).update(u for u, d in dict(near).items() if u in other and d < l_o)
        for v in sorted(reach):
            if visits[v] >= t_o and hits[v] >= t_p * seen[v]:
                subgoals[v] = frozenset(reach.pop(v))
    return subgoals


@pytest.mark.parametrize("seed, t_o, l_o", [(0, 1, 20), (1, 30, 5), (2, 40, 3)])
def test_subgoals_and_initiation_sets_equal_the_lcut_reference(seed, t_o, l_o):
    path = random_walk(two_rooms(), 3000, seed)
    rng = np.random.default_rng(seed)
    steps = [(s, t, bool(rng.random() < 0.01)) for s, t in zip(path, path[1:])]
    options = dict(t_o=t_o, t_p=0.2, psi=-0.075, l_o=l_o, h=700, update_frequency=150)
    lgp = LocalGraphPartitioning(**options)
    new = []
    for s, t, done in steps:
        new.extend(lgp.observe(s, 0, t, done) or [])
    expected = _lcut_reference(steps, **options)
    assert lgp.subgoals == expected and list(lgp.subgoals) == list(expected) == new
    assert expected and all(expected.values())
    assert all(abs(g[0] - DOOR[0]) + abs(g[1] - DOOR[1]) <= 1 for g in expected)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"t_o": 0}, "t_o"), ({"t_p": 1.5}, "t_p"), ({"h": 1}, "h"), ({"l_o": 2.5}, "l_o"), ({"l_o": 1}, "l_o"), ({"update_frequency": True}, "update_frequency")],
)
def test_lgp_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LocalGraphPartitioning(**kwargs)


def _dense_prefix_ncuts(P):
    """Reference: N̂cut of every prefix split by cumulative sums over the dense matrix."""
    n = P.shape[0]
    out = []
    for k in range(1, n):
        c_ab, c_ba = P[:k, k:].sum(), P[k:, :k].sum()
        c_av, c_bv = P[:k].sum(), P[k:].sum()
        cut = c_ab + c_ba
        out.append(0.0 if cut == 0 else cut / (c_av + c_ba) + cut / (c_bv + c_ab))
    return np.array(out)


def test_prefix_ncuts_from_edges_equal_the_dense_sums():
    """The O(edges + n) prefix cuts are exactly the dense sums for integer counts."""
    from ogahc_nx.lgp import _prefix_ncuts

    rng = np.random.default_rng(0)
    for _ in range(50):
        n = int(rng.integers(2, 40))
        P = (rng.integers(0, 4, size=(n, n)) * (rng.random((n, n)) < 0.25)).astype(float)
        assert np.array_equal(_prefix_ncuts(P), _dense_prefix_ncuts(P))


def test_lgp_window_counts_and_boundary_hits():
    """Counts of a window with repeated and self transitions; hits are sources of cut edges."""
    path = random_walk(two_rooms(), 3000, 5)
    lgp = LocalGraphPartitioning(t_o=1, h=1000, update_frequency=1000)
    seen_N = []
    cut = lgp._cut

    def spy(N, states):
        seen_N.append((N.copy(), list(states)))
        return cut(N, states)

    lgp._cut = spy
    for s, t in zip(path, path[1:]):
        lgp.observe(s, 0, t)
    N, states = seen_N[-1]
    index = {v: i for i, v in enumerate(states)}
    expected = np.zeros_like(N)
    for s, t in list(zip(path, path[1:]))[-1000:]:
        expected[index[s], index[t]] += 1
    assert np.array_equal(N, expected) and N.sum() == 1000
    assert lgp.n_accepted >= 1 and DOOR in lgp.hits
    # both ends of the door's edges are hits (L-Cut), not only the sources
    assert sum(1 for v in lgp.hits if abs(v[0] - DOOR[0]) + abs(v[1] - DOOR[1]) == 1) >= 1


def _near_reference(window, v, l_o):
    """States with a directed path of fewer than l_o steps to v in the window's graph."""
    G = nx.DiGraph(list(window))
    if v not in G:
        return set()
    dist = nx.single_source_shortest_path_length(G.reverse(copy=True), v, cutoff=l_o - 1)
    return set(dist) - {v}


@pytest.mark.parametrize("seed, l_o, h", [(0, 20, 1000), (1, 3, 50), (2, 2, 7)])
def test_near_equals_a_networkx_reference_on_random_walks(seed, l_o, h):
    path = random_walk(two_rooms(), 600, seed)
    lgp = LocalGraphPartitioning(l_o=l_o, h=h, update_frequency=10_000)
    for s, t in zip(path, path[1:]):
        lgp.observe(s, 0, t)
    for v in sorted(set(path)) + [(99, 99)]:
        assert lgp.near(v) == _near_reference(lgp.window, v, l_o), v


def test_near_is_directed_and_bounded_by_the_lag():
    lgp = LocalGraphPartitioning(l_o=3)
    for s, t in [(0, 1), (1, 2), (2, 3), (3, 4)]:
        lgp.observe(s, 0, t)
    assert lgp.near(4) == {2, 3}  # 1 is 3 hops away, not less than l_o
    assert lgp.near(0) == set()  # nothing leads to 0


def test_terminal_skill_is_the_lag_ball_around_the_terminal_state():
    from ogahc_nx.agents import LGPDiscovery

    goal, t_o, l_o, h, every = (2, 9), 5, 6, 300, 50
    path = random_walk(two_rooms(), 3000, 4)
    d = LGPDiscovery(t_o=t_o, h=h, update_frequency=every, l_o=l_o, terminal_skills=True)
    first = None
    for s, t in zip(path, path[1:]):
        window = list(d.lgp.window) + [(s, t)]
        d.observe(s, 0, t, t == goal)
        if first is None and ("terminal", goal) in d.skills:
            assert d.n_steps % every == 0  # made at an LGP update
            assert d.lgp.visits[goal] >= t_o
            expected = _near_reference(window[-h:], goal, l_o)
            first = d.skills[("terminal", goal)]
            assert first.kind == "terminal" and first.terminal_state == goal
            assert first.initiation_set == expected and first.target == {goal}
            assert first.region == expected | {goal}
        elif first is None and d.n_steps % every == 0 and goal in {u for u, _ in window}:
            assert d.lgp.visits[goal] < t_o  # due but not made: too few visits
    assert first is not None
    assert d.skills[("terminal", goal)] is first  # fixed once made
    assert sum(kind == "terminal" for kind, _ in d.skills) == 1


def test_psi_has_the_package_sign_and_the_old_positive_default_is_deprecated():
    path = random_walk(two_rooms(), 2000, 0)
    runs = {}
    for psi in (-0.075, 0.075):
        if psi > 0:
            with pytest.warns(DeprecationWarning, match="give psi=-0.075"):
                lgp = LocalGraphPartitioning(t_o=1, psi=psi, h=500, update_frequency=100)
        else:
            lgp = LocalGraphPartitioning(t_o=1, psi=psi, h=500, update_frequency=100)
        for s, t in zip(path, path[1:]):
            lgp.observe(s, 0, t)
        runs[psi] = (lgp.psi, lgp.n_accepted, dict(lgp.subgoals))
    assert runs[0.075] == runs[-0.075] and runs[-0.075][0] == -0.075 and runs[-0.075][1] > 0
    # a cut of N̂cut 0 is never accepted with psi = 0 (-N̂cut > psi is strict)
    assert LocalGraphPartitioning(psi=0.0).psi == 0.0


@pytest.mark.parametrize("psi", [0.2, 1e-9, float("inf")])
def test_other_positive_psi_is_an_error_that_gives_the_negative(psi):
    with pytest.raises(ValueError, match=f"psi must be <= 0 .* give psi={-psi!r}"):
        LocalGraphPartitioning(psi=psi)


def test_nan_psi_is_refused():
    with pytest.raises(ValueError, match="psi must be a real number, got nan"):
        LocalGraphPartitioning(psi=float("nan"))
