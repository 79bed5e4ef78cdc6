"""The defaults of psi: the paper's -0.075 for the API's Algorithm 1 and OGAHC and for an
online analysis; the automatic stop for an offline analysis (the command line's default)."""
import pytest

import ogahc_nx as ox
from ogahc_nx.analysis import analyse_transitions, pipeline
from reference import grid_rooms


def test_ncut_default_psi_of_the_api_is_the_papers():
    assert pipeline.DEFAULT_ONLINE_PSI == -0.075 == ox.OGAHC().psi
    G = ox.transition_graph(grid_rooms()[0])
    assert ox.agglomerative_clustering(G) == ox.agglomerative_clustering(G, psi=-0.075)


def test_offline_analysis_stops_automatically_by_default():
    assert pipeline.DEFAULT_PSI == "auto"
    G = ox.transition_graph(grid_rooms()[0])
    result = analyse_transitions(G, betweenness_k=0)
    assert result.parameters["psi"] == "auto"
    assert result.partition == ox.agglomerative_clustering(G, psi="auto")


def test_m_criterion_still_needs_psi_or_n_clusters():
    G = ox.transition_graph(grid_rooms()[0])
    with pytest.raises(ValueError, match="give exactly one of psi"):
        ox.agglomerative_clustering(G, criterion="m")
