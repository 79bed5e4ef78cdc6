"""The two engines behind one interface (``_engine.ENGINE_METHODS``), and switching them."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ogahc_nx as ox
from ogahc_nx._engine import ENGINE_METHODS
from ogahc_nx._python_engine import PythonEngine
from reference import literal_algorithm_1_on_edges, random_transitions

pytest.importorskip("numba")
from ogahc_nx._kernel import Kernel  # noqa: E402

seeds = st.integers(0, 2**32 - 1)


def random_edges(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 30))
    G = ox.transition_graph(random_transitions(rng, n, n_transitions=int(rng.integers(n, 6 * n))))
    return G


def state(engine):
    """Everything the common methods report, as plain values, clusters named by id.

    (Which slot a merged cluster keeps is each engine's own choice.)
    """
    ids, values, sizes = engine.merges()
    alive, size, volume, key, sid = (a.tolist() for a in engine.slots())
    stamp = engine.stamps().tolist()
    clusters = sorted((sid[x], size[x], volume[x], key[x], stamp[x]) for x in range(len(alive)) if alive[x])
    masses = sorted((sid[i], sid[j], w) for i, j, w in zip(*(a.tolist() for a in engine.masses())))
    return (engine.n_merges, engine.n_clusters, ids.tolist(), values.tobytes(), sizes.tolist(),
            np.asarray(engine.merge_masses()).tobytes(), clusters, masses,
            engine.leaf_clusters().tolist(), engine.merge_tuples(0))


def test_both_engines_have_the_common_methods():
    for cls in (PythonEngine, Kernel):
        assert all(hasattr(cls, name) for name in ENGINE_METHODS), cls


@settings(max_examples=40, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.integers(1, 5))
def test_the_engines_report_the_same_state_step_by_step(seed, criterion, k):
    G = random_edges(seed)
    agg = ox.Agglomeration(G, criterion=criterion)
    I, J, W, volume = agg._edges
    engines = [PythonEngine(agg.n, I, J, W, volume, criterion, []),
               Kernel(agg.n, I, J, W, volume, criterion, np.zeros((0, agg.n), dtype=np.int64))]
    while True:
        made = [e.step(None, k) for e in engines]
        assert made[0] == made[1]
        assert state(engines[0]) == state(engines[1])
        if not made[0]:
            break
    for e in engines:
        e.run(None, None)
    assert state(engines[0]) == state(engines[1])


@settings(max_examples=40, deadline=None)
@given(seeds, st.sampled_from(["ncut", "m"]), st.integers(1, 4), st.sampled_from(["python", "numba"]))
def test_steps_of_either_engine_equal_the_literal_algorithm(seed, criterion, k, engine):
    G = random_edges(seed)
    edges = list(ox.weights.weighted_edges(G, "uniform" if criterion == "m" else "off_policy"))
    want = literal_algorithm_1_on_edges(sorted(G), edges, criterion=criterion, n_clusters=k)
    agg = ox.Agglomeration(G, criterion=criterion)
    if engine == "numba":
        agg.run(n_clusters=len(G), engine="numba")  # started, no merge yet
    list(agg.steps(n_clusters=k))
    assert agg.engine_ == engine
    assert agg.partition() == want


def test_a_python_run_cannot_switch_to_the_kernel_and_a_kernel_run_can_switch_to_python():
    G = random_edges(7)
    agg = ox.Agglomeration(G)
    next(agg.steps())
    with pytest.raises(ValueError, match="compiled engine cannot take over"):
        agg.run(psi=-0.5, engine="numba")
    assert agg.run(psi=-0.5) == ox.Agglomeration(G).run(psi=-0.5, engine="python")
    nb = ox.Agglomeration(G)
    nb.run(n_clusters=len(G) - 2, engine="numba")
    assert nb.run(psi=-0.5, engine="python") == ox.Agglomeration(G).run(psi=-0.5, engine="python")
    assert nb.engine_ == "python"
    py = ox.Agglomeration(G)
    py.run(psi=-0.5, engine="python")
    assert nb.merges == py.merges
    assert nb.merge_masses().tobytes() == py.merge_masses().tobytes()
