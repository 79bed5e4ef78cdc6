"""OGAHC's ``engine="auto"`` moves a long run to the compiled kernels, with the same partitions."""
import os
import subprocess
import sys

import pytest

import ogahc_nx as ox
from ogahc_nx import _engine, online
from ogahc_nx.envs import ClusterGridMDP, sample_trajectory

pytest.importorskip("numba")


def batches(seed, n=3000, size=300):
    mdp = ClusterGridMDP(10, 4, seed=seed)
    T = mdp.decode_transitions(sample_trajectory(mdp, n, seed=seed))
    return [T[i:i + size] for i in range(0, n, size)], mdp.actions


def run(engine, seed=0, rho=1):
    parts, actions = batches(seed)
    c = ox.OGAHC(rho=rho, engine=engine, actions=actions)
    partitions, engines = [], []
    for batch in parts:
        partitions.append(c.update(batch))
        engines.append(c.engine_)
    return partitions, engines, c


@pytest.fixture
def kernels(monkeypatch):
    """Set what the switch sees: kernels loaded in this process, kernels warm in the cache."""
    asked = []

    def setup(loaded, warm, seconds=1e-9):
        monkeypatch.setattr(online, "kernels_loaded", lambda: loaded)
        monkeypatch.setattr(online, "kernels_load_without_compiling", lambda: asked.append(1) or warm)
        monkeypatch.setattr(online, "AUTO_SWITCH_SECONDS", seconds)
        return asked
    return setup


@pytest.mark.parametrize("seed, rho", [(0, 1), (3, 0), (5, 10)])
def test_a_long_run_moves_to_the_kernels_with_the_same_partitions(kernels, seed, rho):
    kernels(loaded=False, warm=True)
    partitions, engines, _ = run("auto", seed, rho)
    python, python_engines, _ = run("python", seed, rho)
    assert engines == ["python"] + ["numba"] * (len(engines) - 1)
    assert set(python_engines) == {"python"}
    assert partitions == python  # bit for bit: the same frozensets at every update


def test_a_cold_cache_keeps_the_python_engine_and_is_asked_once(kernels):
    asked = kernels(loaded=False, warm=False)
    _, engines, _ = run("auto")
    assert set(engines) == {"python"}
    assert len(asked) == 1


def test_nothing_is_asked_before_the_python_engine_took_its_time(kernels):
    asked = kernels(loaded=False, warm=True, seconds=3600.0)
    _, engines, _ = run("auto")
    assert set(engines) == {"python"} and not asked


def test_kernels_loaded_in_this_process_are_used_from_the_first_update(kernels):
    kernels(loaded=True, warm=False)
    assert set(run("auto")[1]) == {"numba"}
    assert set(run("python")[1]) == {"python"}  # an explicit engine is kept


def test_kernels_loaded_tells_what_this_process_has_loaded(monkeypatch):
    G = ox.transition_graph([(0, 0, 1), (1, 0, 0), (1, 1, 2), (2, 0, 1)])
    ox.agglomerative_clustering(G, psi=-0.075, engine="numba")
    assert _engine.kernels_loaded(("cluster",))
    monkeypatch.delitem(sys.modules, "ogahc_nx._kernel")
    assert not _engine.kernels_loaded(("cluster",))
    assert not _engine.kernels_loaded(("cluster", "smooth"))


def test_a_saved_and_loaded_clusterer_switches_as_a_new_one(kernels, tmp_path):
    kernels(loaded=False, warm=True)
    parts, actions = batches(1)
    c = ox.OGAHC(actions=actions)
    c.update(parts[0])
    c.save(tmp_path / "c.json")
    d = ox.OGAHC.load(tmp_path / "c.json")
    assert d.engine_ is None
    d.update(parts[1])
    d.update(parts[2])
    assert d.engine_ == "numba" and d.partition


def test_with_numbas_jit_disabled_auto_stays_in_python():
    code = ("import ogahc_nx as ox, ogahc_nx._kernel\n"
            "from ogahc_nx import _engine, online\n"
            "online.AUTO_SWITCH_SECONDS = 0.0\n"
            "c = ox.OGAHC()\n"
            "c.update([(0, 0, 1), (1, 0, 0), (1, 1, 2)]); c.update([(2, 0, 1)])\n"
            "print(_engine.kernels_loaded(), _engine.kernels_load_without_compiling(), c.engine_)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "NUMBA_DISABLE_JIT": "1"})
    assert out.stdout.split() == ["False", "False", "python"]


@pytest.mark.parametrize("engine", ["python", "numba", "auto"])
def test_save_and_load_keep_the_engine(engine, tmp_path):
    c = ox.OGAHC(engine=engine)
    c.update([(0, 0, 1), (1, 0, 0)])
    c.save(tmp_path / "c.json")
    assert ox.OGAHC.load(tmp_path / "c.json").engine == engine
