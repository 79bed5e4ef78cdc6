"""What the accordance experiments of Section 4 rely on: the MDPs, the ε schedule, the scoring."""
import math

import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.envs import epsilon_schedule, sample_trajectory
from ogahc_nx.experiments import derive_seed, task_seeds
from ogahc_nx.experiments.figure1 import CHIS, EPSILON_DECAYS, cluster_grid_mdp, score, trajectory
from ogahc_nx.experiments.figure2 import online_task


@pytest.fixture(scope="module")
def seqs():
    return task_seeds(0, 3)


# -- the MDPs ----------------------------------------------------------------------------
def test_mdps_have_the_papers_shape(seqs):
    for seq in seqs:
        mdp = cluster_grid_mdp(seq)
        assert mdp.n_states == 400 and mdp.n_actions == 4
        assert mdp.start == (0, 0) and mdp.terminal == (19, 19)
        assert len(mdp.ground_truth) == 7
        assert sorted(s for c in mdp.ground_truth for s in c) == sorted(mdp.states)
        assert set(mdp.actions) == {(-1, 0), (1, 0), (0, -1), (0, 1)}


def test_mdps_differ_between_tasks_and_repeat_within(seqs):
    truths = [cluster_grid_mdp(s).ground_truth for s in seqs]
    assert truths[0] != truths[1] != truths[2]
    assert cluster_grid_mdp(seqs[0]).ground_truth == truths[0]


@pytest.mark.parametrize("chi", CHIS)
def test_the_same_mdp_structure_for_every_chi(seqs, chi):
    base, mdp = cluster_grid_mdp(seqs[0], 0.0), cluster_grid_mdp(seqs[0], chi)
    assert mdp.ground_truth == base.ground_truth
    assert np.array_equal(mdp.deterministic_successor, base.deterministic_successor)
    P = mdp.transition_tensor()
    assert np.allclose(P.sum(axis=2), 1.0)
    s, a = 8 * 20 + 8, 1  # an interior state: d(s, a) keeps 1 - 8 chi / 9
    assert P[s, a, mdp.deterministic_successor[s, a]] == pytest.approx(1 - 8 * chi / 9)


def test_deterministic_mdp_moves_only_along_its_connectivity_graph(seqs):
    mdp = cluster_grid_mdp(seqs[1])
    T = trajectory(mdp, seqs[1], 2000)
    Gc = mdp.connectivity_graph
    for s, a, t in T.tolist():
        u, v = mdp.states[s], mdp.states[t]
        assert u == v or Gc.has_edge(u, v)


# -- the ε schedule ----------------------------------------------------------------------
@pytest.mark.parametrize("decay", EPSILON_DECAYS)
def test_epsilon_schedule_of_the_sweep(decay):
    eps = epsilon_schedule(25000, decay)
    assert eps[0] == 1.0
    assert eps[-1] == pytest.approx((1 - decay) ** 24999)
    assert np.all(np.diff(eps) <= 0)
    if decay == 0:
        assert np.all(eps == 1.0)


def test_faster_decay_visits_fewer_states(seqs):
    mdp = cluster_grid_mdp(seqs[0])
    visited = [len(set(trajectory(mdp, seqs[0], 25000, epsilon_decay=d)[:, [0, 2]].ravel().tolist()))
               for d in EPSILON_DECAYS]
    assert visited[0] == 400
    assert visited == sorted(visited, reverse=True)


def test_trajectories_depend_on_the_condition_and_the_task(seqs):
    mdp = cluster_grid_mdp(seqs[0])
    a = trajectory(mdp, seqs[0], 500)
    assert np.array_equal(a, trajectory(mdp, seqs[0], 500))
    assert not np.array_equal(a, trajectory(mdp, seqs[0], 500, epsilon_decay=1e-3))
    assert not np.array_equal(a, trajectory(cluster_grid_mdp(seqs[1]), seqs[1], 500))
    assert derive_seed(seqs[0], "trajectory", 0.0, 0.0) != derive_seed(seqs[0], "mdp")


# -- the scoring conventions -------------------------------------------------------------
def test_ground_truth_scores_one_against_itself(seqs):
    mdp = cluster_grid_mdp(seqs[2])
    assert score(mdp.ground_truth, mdp.ground_truth, mdp.states) == 1.0


def test_no_clustering_counts_as_one_cluster(seqs):
    mdp = cluster_grid_mdp(seqs[2])
    sizes = np.array([len(c) for c in mdp.ground_truth], dtype=float)
    # one cluster agrees with the truth exactly on the same-cluster pairs
    assert score([frozenset(mdp.states)], mdp.ground_truth, mdp.states) == pytest.approx((sizes**2).sum() / 400**2)
    # ... which is what an empty partition scores: every state unvisited, one extra cluster
    assert score([], mdp.ground_truth, mdp.states) == score([frozenset(mdp.states)], mdp.ground_truth, mdp.states)


def test_unvisited_states_form_one_extra_cluster(seqs):
    mdp = cluster_grid_mdp(seqs[0])
    truth = mdp.ground_truth
    visited = [frozenset(list(c)[: len(c) // 2]) for c in truth]
    rest = frozenset(mdp.states) - frozenset().union(*visited)
    assert score(visited, truth, mdp.states) == ox.accordance(visited + [rest], truth)


def test_online_task_scores_stay_in_range_and_clusterings_only_refine(seqs):
    params = {"n_transitions": 1500, "every": 500, "psi": -0.075, "rhos": [0, 2], "ms": [500, 1500]}
    res = online_task({"index": 0, "seq": seqs[0], "params": params})
    rows = res["rows"]
    assert len(rows) == (2 + 2) * 3
    assert all(0.0 <= r["accordance"] <= 1.0 for r in rows)
    assert res["self_accordance"] == 1.0
    for rho in (0, 2):
        ks = [r["n_clusters"] for r in rows if r["method"] == "ogahc" and r["rho"] == rho]
        assert ks == sorted(ks)  # consistency: clusters are only ever split
    mdp = cluster_grid_mdp(seqs[0])
    late = [r for r in rows if r["method"] == "offline" and r["m"] == 1500]
    assert [r["n_clusters"] for r in late[:2]] == [1, 1]
    assert math.isclose(late[0]["accordance"], score([frozenset(mdp.states)], mdp.ground_truth, mdp.states))


def test_adjusted_rand_index_columns_come_last_and_agree_with_the_metric(seqs):
    from ogahc_nx.experiments.figure1 import linkage_task, summarize_linkage
    from ogahc_nx.experiments.figure2 import summarize_online

    params = {"n_transitions": 1500, "every": 500, "psi": -0.075, "rhos": [0], "ms": [1000]}
    rows = online_task({"index": 0, "seq": seqs[0], "params": params})["rows"]
    assert all(list(r)[-1] == "adjusted_rand_index" for r in rows)
    assert list(rows[0])[:-1] == ["mdp", "method", "rho", "m", "t", "accordance", "n_clusters"]
    assert [r["adjusted_rand_index"] for r in rows if r["method"] == "offline" and r["t"] < 1000] == [0.0]
    summary = summarize_online(rows, params)
    ogahc = [r["adjusted_rand_index"] for r in rows if r["method"] == "ogahc"]
    assert summary["average_adjusted_rand_index"]["ogahc"]["0"]["mean"] == pytest.approx(np.mean(ogahc))

    lparams = {"n_transitions": 800, "n_clusters": 7, "epsilon_decays": [0.0], "chis": [0.0],
               "criteria": ["m_uniform", "ncut_on_policy", "ncut_off_policy"]}
    lrows = linkage_task({"index": 0, "seq": seqs[0], "params": lparams})["rows"]
    assert all(list(r)[-1] == "adjusted_rand_index" and -1 <= r["adjusted_rand_index"] <= 1 for r in lrows)
    assert list(lrows[0])[:-1] == ["mdp", "panel", "criterion", "epsilon_decay", "chi", "accordance",
                                   "accordance_visited", "n_clusters", "n_visited"]
    entry = summarize_linkage(lrows, lparams)["panels"]["chi"][0]
    assert entry["adjusted_rand_index"]["m_uniform"]["mean"] == pytest.approx(
        np.mean([r["adjusted_rand_index"] for r in lrows if r["panel"] == "chi" and r["criterion"] == "m_uniform"]))


def test_sample_trajectory_is_reproducible_for_an_int_seed(seqs):
    mdp = cluster_grid_mdp(seqs[0])
    s = derive_seed(seqs[0], "x")
    assert np.array_equal(sample_trajectory(mdp, 300, seed=s), sample_trajectory(mdp, 300, seed=s))
