import random
from collections import Counter
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox


def brute_accordance(P1, P2, S):
    lab1 = {v: i for i, c in enumerate(P1) for v in c}
    lab2 = {v: i for i, c in enumerate(P2) for v in c}
    agree = sum((lab1[s] == lab1[t]) == (lab2[s] == lab2[t]) for s in S for t in S)
    return agree / len(S) ** 2


labelings = st.lists(st.integers(0, 5), min_size=1, max_size=40)


@settings(max_examples=80, deadline=None)
@given(labelings, st.randoms())
def test_matches_brute_force(labels, rnd):
    n = len(labels)
    other = [rnd.randrange(4) for _ in range(n)]
    P1 = [{i for i in range(n) if labels[i] == k} for k in set(labels)]
    P2 = [{i for i in range(n) if other[i] == k} for k in set(other)]
    assert ox.accordance(P1, P2) == pytest.approx(brute_accordance(P1, P2, range(n)))
    assert ox.accordance(P1, P1) == 1.0
    assert ox.accordance(P1, P2) == pytest.approx(ox.accordance(P2, P1))


def test_missing_nodes():
    P1, P2 = [{0, 1}], [{0, 1}]
    S = [0, 1, 2, 3]
    # singleton: 2 and 3 are singletons in both -> identical partitions
    assert ox.accordance(P1, P2, S) == 1.0
    # cluster: in P1 {2, 3} form one extra cluster, in P2 too -> identical
    assert ox.accordance(P1, P2, S, missing="cluster") == 1.0
    assert ox.accordance(P1, [{0, 1}, {2}], S, missing="cluster") == pytest.approx(
        brute_accordance([{0, 1}, {2, 3}], [{0, 1}, {2}, {3}], S)
    )
    with pytest.raises(ValueError, match=r"P1 does not contain nodes \[2, 3\]"):
        ox.accordance(P1, P2, S, missing="error")


def test_bad_partitions():
    with pytest.raises(ValueError, match="not a partition"):
        ox.accordance([{0, 1}, {1}], [{0, 1}])
    with pytest.raises(ValueError, match="missing must be"):
        ox.accordance([{0}], [{0}], missing="drop")
    with pytest.raises(ValueError, match="at least one node"):
        ox.accordance([], [])


def test_large_partitions_are_exact():
    # 200,000 states: n^2 = 4e10 ordered pairs; the float result must equal the exact
    # fraction counted with Python integers from the labels (a Counter of label pairs).
    n = 200_000
    rnd = random.Random(0)
    lab = [rnd.randrange(50) for _ in range(n)]
    P1 = [set() for _ in range(50)]
    for i, k in enumerate(lab):
        P1[k].add(i)
    P2 = [set(range(0, n, 2)), set(range(1, n, 2))]
    joint = Counter((k, i % 2) for i, k in enumerate(lab))
    a, b = Counter(lab), Counter(i % 2 for i in range(n))
    same_both = sum(c * c for c in joint.values())
    agree = n * n - (sum(c * c for c in a.values()) + sum(c * c for c in b.values()) - 2 * same_both)
    assert ox.accordance([c for c in P1 if c], P2) == float(Fraction(agree, n * n))


# -- the adjusted Rand index ---------------------------------------------------------------
def brute_pair_counts(P1, P2, S):
    """Unordered pairs of distinct states: (together in both, only in P1, only in P2, in neither)."""
    lab1 = {v: i for i, c in enumerate(P1) for v in c}
    lab2 = {v: i for i, c in enumerate(P2) for v in c}
    S = list(S)
    kinds = Counter()
    for i, s in enumerate(S):
        for t in S[i + 1:]:
            kinds[lab1[s] == lab1[t], lab2[s] == lab2[t]] += 1
    return kinds[True, True], kinds[True, False], kinds[False, True], kinds[False, False]


def brute_ari(P1, P2, S):
    # the pair-count form of Hubert & Arabie's index (no contingency table involved)
    n11, n10, n01, n00 = brute_pair_counts(P1, P2, S)
    den = (n00 + n01) * (n01 + n11) + (n00 + n10) * (n10 + n11)
    return 1.0 if den == 0 else 2 * (n00 * n11 - n01 * n10) / den


@settings(max_examples=80, deadline=None)
@given(labelings, st.randoms())
def test_adjusted_rand_index_matches_brute_pair_count(labels, rnd):
    n = len(labels)
    other = [rnd.randrange(4) for _ in range(n)]
    P1 = [{i for i in range(n) if labels[i] == k} for k in set(labels)]
    P2 = [{i for i in range(n) if other[i] == k} for k in set(other)]
    ari = ox.adjusted_rand_index(P1, P2)
    assert ari == pytest.approx(brute_ari(P1, P2, range(n)))
    assert ari == pytest.approx(ox.adjusted_rand_index(P2, P1))
    assert ox.adjusted_rand_index(P1, P1) == 1.0
    assert -1.0 <= ari <= 1.0


def test_adjusted_rand_index_known_values():
    # Hubert & Arabie's standard small cases (the values scikit-learn documents too)
    assert ox.adjusted_rand_index([{0, 1}, {2, 3}], [{0, 1}, {2}, {3}]) == pytest.approx(4 / 7)
    assert ox.adjusted_rand_index([{0, 1}, {2, 3}], [{0, 2}, {1, 3}]) == -0.5
    assert ox.adjusted_rand_index([{0, 1, 2, 3}], [{0}, {1}, {2}, {3}]) == 0.0
    # undefined (both trivial and equal): identical partitions score 1
    assert ox.adjusted_rand_index([{0}, {1}, {2}], [{0}, {1}, {2}]) == 1.0
    assert ox.adjusted_rand_index([{0, 1, 2}], [{0, 1, 2}]) == 1.0
    assert ox.adjusted_rand_index([{0}], [{0}]) == 1.0


def test_adjusted_rand_index_is_zero_on_average_over_relabellings():
    # "adjusted for chance": the mean over all permutations of P2's states is exactly 0
    from itertools import permutations

    P1 = [{0, 1, 2}, {3, 4}, {5}]
    sizes = [2, 2, 2]
    total, count = 0.0, 0
    for perm in permutations(range(6)):
        it = iter(perm)
        P2 = [{next(it) for _ in range(k)} for k in sizes]
        total += ox.adjusted_rand_index(P1, P2)
        count += 1
    assert total / count == pytest.approx(0.0, abs=1e-12)


def test_adjusted_rand_index_missing_nodes_and_errors():
    S = [0, 1, 2, 3]
    assert ox.adjusted_rand_index([{0, 1}], [{0, 1}, {2}], S, missing="cluster") == pytest.approx(
        brute_ari([{0, 1}, {2, 3}], [{0, 1}, {2}, {3}], S))
    with pytest.raises(ValueError, match=r"P2 does not contain nodes \[2, 3\]"):
        ox.adjusted_rand_index([{0, 1}, {2, 3}], [{0, 1}], S, missing="error")
    with pytest.raises(ValueError, match="adjusted_rand_index needs at least one node"):
        ox.adjusted_rand_index([], [])
    with pytest.raises(ValueError, match="not a partition"):
        ox.adjusted_rand_index([{0, 1}, {1}], [{0, 1}])


def test_baselines_on_the_grid_of_section_4():
    # the trivial partitions score high on the unadjusted ratio, 0 on the adjusted index
    from ogahc_nx.envs import ClusterGridMDP

    mdp = ClusterGridMDP(20, 7, seed=0)
    singletons = [{s} for s in mdp.states]
    one = [set(mdp.states)]
    assert ox.accordance(singletons, mdp.ground_truth) > 0.8
    assert ox.accordance(one, mdp.ground_truth) < 0.3
    assert ox.adjusted_rand_index(singletons, mdp.ground_truth) == 0.0
    assert ox.adjusted_rand_index(one, mdp.ground_truth) == 0.0
