"""The defaults of psi. The API's Algorithm 1 and OGAHC and an online analysis stop at the
criterion's psi (the paper's -0.075 for Ncut, 50 for M); an offline analysis (the command
line's default) stops automatically."""
import networkx as nx

import ogahc_nx as ox
from ogahc_nx.analysis import analyse_transitions, check_parameters, pipeline
from ogahc_nx.validation import DEFAULT_PSI, M_PSI, PAPER_PSI
from reference import grid_rooms, literal_algorithm_1


def test_ncut_default_psi_of_the_api_is_the_papers():
    assert ox.OGAHC().psi == DEFAULT_PSI["ncut"] == -0.075
    assert check_parameters(online_every=10)["psi"] == -0.075
    G = ox.transition_graph(grid_rooms()[0])
    assert ox.agglomerative_clustering(G) == ox.agglomerative_clustering(G, psi=-0.075)


def test_offline_analysis_stops_automatically_by_default():
    assert pipeline.DEFAULT_OFFLINE_PSI == "auto" == check_parameters()["psi"]
    assert check_parameters(criterion="m")["psi"] == "auto"
    G = ox.transition_graph(grid_rooms()[0])
    result = analyse_transitions(G, betweenness_k=0)
    assert result.parameters["psi"] == "auto"
    assert result.partition == ox.agglomerative_clustering(G, psi="auto")


def test_m_has_its_own_default_psi_everywhere():
    T, rooms, doors = grid_rooms(8, 8)  # rooms of 64 states: joining them costs M > 50
    G = ox.transition_graph(T)
    assert DEFAULT_PSI["m"] == M_PSI == 50.0 and M_PSI != PAPER_PSI
    expected = ox.agglomerative_clustering(G, criterion="m", psi=M_PSI)
    assert sorted(map(len, expected)) == [64, 65]  # the two rooms, the door with one
    assert ox.agglomerative_clustering(G, criterion="m") == expected
    assert ox.OGAHC(criterion="m").psi == M_PSI
    assert check_parameters(criterion="m", online_every=10)["psi"] == M_PSI
    assert check_parameters(criterion="m", n_clusters=3)["psi"] is None
    assert analyse_transitions(G, criterion="m", psi=M_PSI, betweenness_k=0).partition == expected
    assert ox.offline_clustering(T, criterion="m") == expected
    clusterer = ox.OGAHC(criterion="m", rho=0)
    assert [sorted(map(sorted, P)) for P in ox.ogahc_partitions(T, every=len(T), criterion="m", rho=0)] \
        == [sorted(map(sorted, clusterer.update(T)))]


def test_the_m_default_is_the_literal_algorithm_1s_on_small_rooms():
    G = ox.transition_graph(grid_rooms(3, 3)[0])
    assert ox.agglomerative_clustering(G, criterion="m") == literal_algorithm_1(
        G, criterion="m", psi=M_PSI)


def test_m_with_the_ncut_default_would_never_merge():
    # The reason for the separate default: M >= 0, so psi = -0.075 keeps every singleton.
    G = ox.transition_graph(grid_rooms()[0])
    P = ox.agglomerative_clustering(G, criterion="m", psi=PAPER_PSI)
    assert len(P) == nx.number_of_nodes(G)
