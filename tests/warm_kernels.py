"""Compile the clustering and SMOOTH kernels into Numba's cache, if they are not there.

Run in the background by the root ``conftest.py`` at the start of a full test run
(``python -m pytest``), while the notebooks run: the test workers then load the kernels
from the cache instead of each compiling them (in parallel, about 15-20 s each) on their
first call. Does nothing without Numba or with a warm cache.
"""
from ogahc_nx._engine import kernels_load_without_compiling, numba_available


def main():
    if not numba_available() or kernels_load_without_compiling():
        return
    import ogahc_nx as ox

    transitions = [(0, 0, 1), (1, 0, 0), (1, 1, 2), (2, 0, 1), (2, 1, 3), (3, 0, 2)]
    ox.agglomerative_clustering(ox.transition_graph(transitions), psi=-0.075, engine="numba")
    clusterer = ox.OGAHC(rho=1, engine="numba")
    clusterer.update(transitions)
    clusterer.update([(3, 1, 0)])


if __name__ == "__main__":
    main()
