"""The API's default psi for the Ncut criterion is the command line's (the paper's -0.075)."""
import pytest

import ogahc_nx as ox
from ogahc_nx.analysis import analyse_transitions, pipeline
from reference import grid_rooms


def test_ncut_default_psi_is_the_cli_default():
    assert pipeline.DEFAULT_PSI == -0.075 == ox.OGAHC().psi
    G = ox.transition_graph(grid_rooms()[0])
    assert ox.agglomerative_clustering(G) == ox.agglomerative_clustering(G, psi=-0.075)
    assert ox.agglomerative_clustering(G) == analyse_transitions(G, betweenness_k=0).partition


def test_m_criterion_still_needs_psi_or_n_clusters():
    G = ox.transition_graph(grid_rooms()[0])
    with pytest.raises(ValueError, match="give exactly one of psi"):
        ox.agglomerative_clustering(G, criterion="m")
