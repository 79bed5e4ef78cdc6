"""ogahc_nx.experiments.runner: executors, seeds, atomic outputs; the experiments through the CLI."""
import csv
import json
import math
import multiprocessing
import os

import numpy as np
import pytest

from ogahc_nx.experiments import (
    EXPERIMENTS,
    available_experiments,
    derive_seed,
    get_experiment,
    run_tasks,
    task_seeds,
    write_csv,
    write_summary,
)
from ogahc_nx.experiments import runner


# -- run_tasks ---------------------------------------------------------------------------
def test_run_tasks_in_process_keeps_task_order():
    assert run_tasks(abs, [-3, 1, -2, 0], workers=1, progress=False) == [3, 1, 2, 0]
    assert run_tasks(abs, [], workers=1, progress=False) == []


def test_run_tasks_process_pool_keeps_task_order():
    tasks = [9.0, 1.0, 16.0, 4.0, 25.0]
    assert run_tasks(math.sqrt, tasks, workers=2, progress=False) == [3.0, 1.0, 4.0, 2.0, 5.0]


def test_pool_workers_run_single_threaded_blas(monkeypatch):
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "8")
    env = run_tasks(os.getenv, ["OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"], workers=2, progress=False)
    assert env == ["1", "1"]
    # the parent's environment is restored
    assert "OMP_NUM_THREADS" not in os.environ and os.environ["OPENBLAS_NUM_THREADS"] == "8"


def test_run_tasks_reraises_the_task_error():
    with pytest.raises(ValueError, match="math domain error"):
        run_tasks(math.sqrt, [1.0, -1.0], workers=2, progress=False)
    with pytest.raises(ValueError, match="math domain error"):
        run_tasks(math.sqrt, [1.0, -1.0], workers=1, progress=False)


def test_run_tasks_on_a_given_executor():
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as ex:
        assert run_tasks(abs, [-1, -2], executor=ex, progress=False) == [1, 2]
        with pytest.raises(ValueError, match="not both"):
            run_tasks(abs, [-1], executor=ex, workers=2, progress=False)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_run_tasks_rejects_bad_workers(workers):
    with pytest.raises(ValueError, match="workers"):
        run_tasks(abs, [1], workers=workers, progress=False)


def test_dask_path_on_a_local_cluster(tmp_path):
    # Workers in this process (threads): the path under test is the client's executor,
    # and spawning worker processes on a loaded machine ran into Dask's start-up
    # timeouts and slow-start warnings (this test failed by chance).
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=":0", local_directory=tmp_path) as cluster:
        got = run_tasks(math.sqrt, [4.0, 1.0, 9.0], scheduler=cluster.scheduler_address, progress=False)
    assert got == [2.0, 1.0, 3.0]


# -- seeds -------------------------------------------------------------------------------
def test_task_seeds_do_not_depend_on_the_number_of_tasks():
    small, large = task_seeds(3, 2), task_seeds(3, 10)
    for a, b in zip(small, large):
        assert derive_seed(a, "mdp") == derive_seed(b, "mdp")
    seeds = {derive_seed(s, "mdp") for s in large}
    assert len(seeds) == 10
    assert derive_seed(large[0], "trajectory", 0.0, 1e-5) != derive_seed(large[0], "trajectory", 0.0, 1e-4)
    assert all(0 <= s < 2**32 for s in seeds)


@pytest.mark.parametrize("seed", [-1, 1.0, None, True])
def test_task_seeds_reject_bad_seeds(seed):
    with pytest.raises(ValueError, match="seed"):
        task_seeds(seed, 1)


# -- outputs -----------------------------------------------------------------------------
def test_write_csv_round_trips(tmp_path):
    path = write_csv(tmp_path / "sub" / "t.csv", [{"a": 1, "b": 0.1, "c": None}, {"a": 2, "b": np.float64(1 / 3), "c": "x"}])
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows == [{"a": "1", "b": "0.1", "c": ""}, {"a": "2", "b": repr(1 / 3), "c": "x"}]


def test_write_csv_leaves_nothing_behind_on_error(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old\n")
    with pytest.raises(ValueError, match="no value"):
        write_csv(target, [{"a": 1, "b": 2}, {"a": 3}])
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]


def test_write_summary_stamps_version_and_cleans_numbers(tmp_path):
    import ogahc_nx

    doc = write_summary(tmp_path / "s.json", {"mean": np.float64(0.5), "p": float("nan"), "n": np.int64(3),
                                              "curve": np.array([1.0, 2.0])}, parameters={"n": 3}, seed=7)
    on_disk = json.loads((tmp_path / "s.json").read_text())
    assert on_disk == doc
    assert on_disk["ogahc_nx_version"] == ogahc_nx.__version__
    assert on_disk["seed"] == 7 and on_disk["parameters"] == {"n": 3}
    assert on_disk["mean"] == 0.5 and on_disk["p"] is None and on_disk["n"] == 3 and on_disk["curve"] == [1.0, 2.0]


def test_save_figure_is_atomic_and_closes(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    path = runner.save_figure(fig, tmp_path / "f.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not plt.fignum_exists(fig.number)
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]


# -- registry ----------------------------------------------------------------------------
def test_registry_lists_the_paper_experiments():
    names = available_experiments()
    assert {"linkage", "online"} <= set(names)
    assert set(names) <= set(EXPERIMENTS)
    with pytest.raises(ValueError, match="unknown experiment"):
        get_experiment("nope")


# -- the experiments through the command line (quick runs) -------------------------------
from ogahc_nx.cli import main as cli_main  # noqa: E402


def _cli(*argv):
    return cli_main(["experiment", *argv, "--no-progress"])


def _read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def quick_runs(tmp_path_factory):
    out = {}
    for name in ("linkage", "online"):
        d = tmp_path_factory.mktemp(name)
        assert _cli(name, "--quick", "--workers", "1", "--out", str(d)) == 0
        out[name] = d
    return out


@pytest.mark.parametrize("name, figure", [("linkage", "figure1.png"), ("online", "figure2.png")])
def test_quick_run_writes_csv_json_and_figure(quick_runs, name, figure):
    import ogahc_nx

    d = quick_runs[name]
    outputs = [p.name for p in d.iterdir() if p.name != ".tasks"]
    assert sorted(outputs) == sorted([f"{name}.csv", f"{name}.json", figure])
    assert (d / ".tasks" / name / "sweep.json").exists()  # the finished tasks, for --resume
    assert (d / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((d / f"{name}.json").read_text())
    assert summary["seed"] == 0 and summary["ogahc_nx_version"] == ogahc_nx.__version__
    assert summary["parameters"]["quick"] is True
    assert summary["checks"]["ground_truth_self_accordance"] == 1.0
    rows = _read_csv(d / f"{name}.csv")
    assert rows and all(0.0 <= float(r["accordance"]) <= 1.0 for r in rows)


def test_linkage_csv_has_one_row_per_mdp_and_setting(quick_runs):
    rows = _read_csv(quick_runs["linkage"] / "linkage.csv")
    summary = json.loads((quick_runs["linkage"] / "linkage.json").read_text())
    p = summary["parameters"]
    keys = [(r["mdp"], r["panel"], r["criterion"], float(r["epsilon_decay"]), float(r["chi"])) for r in rows]
    assert len(keys) == len(set(keys))
    n_settings = (len(p["epsilon_decays"]) + len(p["chis"])) * len(p["criteria"])
    assert len(rows) == p["n_mdps"] * n_settings
    assert all(int(r["n_clusters"]) >= p["n_clusters"] for r in rows)
    # the panels share the point chi = 0, epsilon_decay = 0 (the same trajectory)
    shared = {}
    for r in rows:
        if float(r["chi"]) == 0 and float(r["epsilon_decay"]) == 0:
            shared.setdefault((r["mdp"], r["criterion"]), set()).add(r["accordance"])
    assert all(len(v) == 1 for v in shared.values())
    # the summary's means are the CSV's means
    entry = summary["panels"]["chi"][-1]
    acc = [float(r["accordance"]) for r in rows
           if r["panel"] == "chi" and float(r["chi"]) == entry["x"] and r["criterion"] == "m_uniform"]
    assert entry["accordance"]["m_uniform"]["mean"] == pytest.approx(np.mean(acc))


def test_online_csv_has_one_row_per_mdp_setting_and_time(quick_runs):
    rows = _read_csv(quick_runs["online"] / "online.csv")
    summary = json.loads((quick_runs["online"] / "online.json").read_text())
    p = summary["parameters"]
    times = list(range(p["every"], p["n_transitions"] + 1, p["every"]))
    keys = [(r["mdp"], r["method"], r["rho"], r["m"], int(r["t"])) for r in rows]
    assert len(keys) == len(set(keys))
    assert len(rows) == p["n_mdps"] * (len(p["rhos"]) + len(p["ms"])) * len(times)
    assert summary["times"] == times
    # offline before m: the whole state space is one cluster
    before = {r["accordance"] for r in rows if r["method"] == "offline" and int(r["t"]) < int(r["m"])}
    assert before and all(int(r["n_clusters"]) == 1 for r in rows
                          if r["method"] == "offline" and int(r["t"]) < int(r["m"]))
    # average accordance = mean over the measurements
    avg = summary["average_accordance"]["ogahc"]["0"]["mean"]
    acc = [float(r["accordance"]) for r in rows if r["method"] == "ogahc" and r["rho"] == "0"]
    assert avg == pytest.approx(np.mean(acc))


def test_cli_user_errors_exit_2(tmp_path, capsys):
    assert _cli("online", "--quick", "--n-mdps", "0", "--out", str(tmp_path)) == 2
    assert "--n-mdps" in capsys.readouterr().err
    assert _cli("online", "--quick", "--n-transitions", "1234", "--workers", "1", "--out", str(tmp_path)) == 2
    assert "multiple" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("name", ["linkage", "online"])
def test_same_seed_same_numbers_whatever_the_worker_count(quick_runs, tmp_path, name):
    assert _cli(name, "--quick", "--workers", "2", "--out", str(tmp_path)) == 0
    assert (tmp_path / f"{name}.csv").read_bytes() == (quick_runs[name] / f"{name}.csv").read_bytes()
    a = json.loads((tmp_path / f"{name}.json").read_text())
    b = json.loads((quick_runs[name] / f"{name}.json").read_text())
    for doc in (a, b):
        doc.pop("timing"), doc.pop("outputs")
    assert a == b


def test_fewer_mdps_are_a_prefix_of_more(quick_runs, tmp_path):
    assert _cli("linkage", "--quick", "--n-mdps", "1", "--workers", "1", "--out", str(tmp_path)) == 0
    one = _read_csv(tmp_path / "linkage.csv")
    three = _read_csv(quick_runs["linkage"] / "linkage.csv")
    assert one == [r for r in three if r["mdp"] == "0"]


def test_dask_run_gives_the_same_numbers(quick_runs, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        assert _cli("linkage", "--quick", "--scheduler", cluster.scheduler_address, "--out", str(tmp_path)) == 0
    assert (tmp_path / "linkage.csv").read_bytes() == (quick_runs["linkage"] / "linkage.csv").read_bytes()


def test_unreachable_scheduler_is_a_user_error(monkeypatch):
    distributed = pytest.importorskip("distributed")

    def refuse(address, **kw):
        raise OSError(f"Timed out trying to connect to {address}")

    monkeypatch.setattr(distributed, "Client", refuse)
    with pytest.raises(ValueError, match="cannot connect to the Dask scheduler"):
        run_tasks(abs, [1], scheduler="tcp://127.0.0.1:1", progress=False)


# -- resumable sweeps ----------------------------------------------------------------------
#: Runs the command line in a process that dies (``os._exit``, no clean-up, like a kill)
#: right after the first task result is stored: an interruption at a known point.
KILL_AFTER_FIRST_RESULT = """
import os, sys
from ogahc_nx.experiments import checkpoint
keep = checkpoint.TaskStore.put
def keep_then_die(self, key, result):
    keep(self, key, result)
    os._exit(137)
checkpoint.TaskStore.put = keep_then_die
from ogahc_nx.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_killed_sweep_resumes_to_the_same_outputs(quick_runs, tmp_path):
    import subprocess
    import sys

    out = tmp_path / "killed"
    cmd = [sys.executable, "-c", KILL_AFTER_FIRST_RESULT, "experiment", "online", "--quick",
           "--workers", "1", "--no-progress", "--out", str(out)]
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          timeout=600)
    assert proc.returncode == 137, proc.stderr
    store = out / ".tasks" / "online"
    kept = {p.name: p.stat().st_mtime_ns for p in store.glob("*.json") if p.name != "sweep.json"}
    n_tasks = json.loads((quick_runs["online"] / "online.json").read_text())["parameters"]["n_mdps"]
    assert len(kept) == 1 < n_tasks
    assert not (out / "online.csv").exists()
    assert not list(out.glob(".*.tmp")) and not list(store.glob(".*.tmp"))
    assert not list(store.glob("*.pkl"))

    assert _cli("online", "--quick", "--workers", "1", "--resume", "--out", str(out)) == 0
    # the kept results were reused, not recomputed
    assert all(store.joinpath(k).stat().st_mtime_ns == t for k, t in kept.items())
    assert len([p for p in store.glob("*.json") if p.name != "sweep.json"]) == n_tasks
    assert (out / "online.csv").read_bytes() == (quick_runs["online"] / "online.csv").read_bytes()
    assert (out / "figure2.png").read_bytes() == (quick_runs["online"] / "figure2.png").read_bytes()
    a = json.loads((out / "online.json").read_text())
    b = json.loads((quick_runs["online"] / "online.json").read_text())
    for doc in (a, b):
        doc.pop("timing"), doc.pop("outputs")
    assert a == b


def test_resume_refuses_results_of_other_parameters(tmp_path, capsys):
    from ogahc_nx.experiments.checkpoint import ResumeError, TaskStore

    TaskStore(tmp_path / "s", {"experiment": "online", "parameters": {"n_mdps": 3}, "seed": 0})
    with pytest.raises(ResumeError, match=r"other parameters \(parameters.n_mdps: 3 here, 4 asked for\)"):
        TaskStore(tmp_path / "s", {"experiment": "online", "parameters": {"n_mdps": 4}, "seed": 0},
                  resume=True)
    assert _cli("linkage", "--quick", "--n-mdps", "1", "--workers", "1", "--out", str(tmp_path)) == 0
    assert _cli("linkage", "--quick", "--n-mdps", "2", "--workers", "1", "--resume",
                "--out", str(tmp_path)) == 2
    assert "other parameters" in capsys.readouterr().err


def test_damaged_task_result_is_a_clear_error(tmp_path):
    from ogahc_nx.experiments.checkpoint import ResumeError, TaskStore, task_key

    store = TaskStore(tmp_path, {"sweep": 1})
    assert run_tasks(abs, [-1, -2], workers=1, progress=False, store=store) == [1, 2]
    (tmp_path / f"{task_key(abs, -2)}.json").write_bytes(b"\x80\x05garbage")
    with pytest.raises(ResumeError, match="damaged task result"):
        run_tasks(abs, [-1, -2], workers=1, progress=False, store=TaskStore(tmp_path, {"sweep": 1}, resume=True))
    # without resume the old results are discarded and the sweep starts afresh
    assert run_tasks(abs, [-1, -2], workers=1, progress=False, store=TaskStore(tmp_path, {"sweep": 1})) == [1, 2]


def test_pools_fork_from_a_preloaded_server_where_there_is_one(monkeypatch):
    from ogahc_nx.experiments import runner

    if "forkserver" in multiprocessing.get_all_start_methods():
        assert runner._pool_context().get_start_method() == "forkserver"
        # the workers come from the server: the package is imported before their first task
        got = run_tasks(_modules_loaded, [0, 1], workers=2, progress=False)
        assert all(got)
    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    assert runner._pool_context().get_start_method() == "spawn"


def _modules_loaded(_):
    import sys

    return all(m in sys.modules for m in ("numpy", "networkx", "ogahc_nx.experiments.figure1"))
