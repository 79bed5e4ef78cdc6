"""ogahc_nx.experiments.figure4 (Figure 4): a real, seeded --quick run and its determinism."""
import csv
import json

import numpy as np
import pytest

from ogahc_nx.cli import main
from ogahc_nx.experiments import get_experiment, task_seeds
from ogahc_nx.experiments.figure4 import (
    MS,
    RHOS,
    T_OS,
    multitask_experiment,
    multitask_task,
    plot_figure4,
    plot_learning_curves,
    settings,
    _episode_of,
    _final_skills_episode,
)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """One ``ogahc-nx experiment multitask --quick`` run (seed 0), shared by the tests.

    With 20 episodes instead of --quick's 40: every claim below already holds then, and
    the run takes half the time (the settings, runs and workers are --quick's).
    """
    out = tmp_path_factory.mktemp("multitask")
    rc = main(["experiment", "multitask", "--quick", "--episodes", "20", "--out", str(out),
               "--seed", "0", "--workers", "2", "--no-progress"])
    assert rc == 0
    with open(out / "multitask.json", encoding="utf-8") as f:
        summary = json.load(f)
    return out, summary


def _entry(summary, label):
    return next(e for e in summary["settings"] if e["label"] == label)


def _read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


# -- the --quick run -----------------------------------------------------------------------------
def test_quick_run_predefined_beats_no_skills(quick):
    _, summary = quick
    none, predefined = _entry(summary, "none"), _entry(summary, "predefined")
    assert none["reward"]["n"] == predefined["reward"]["n"] == 3
    assert predefined["reward"]["mean"] > none["reward"]["mean"]
    assert summary["comparisons"]["predefined_vs_none"]["p_value"] < 0.05
    assert summary["claims"]["predefined_beats_none"] is True
    assert predefined["gain_share"] == pytest.approx(1.0) and none["gain_share"] == pytest.approx(0.0)


def test_quick_run_skills_appear(quick):
    _, summary = quick
    assert _entry(summary, "predefined")["first_skill_episode"]["median"] == 0  # before learning
    assert _entry(summary, "none")["first_skill_episode"]["runs_with_skills"] == 0
    ogahc = _entry(summary, "ogahc rho=10")
    assert ogahc["first_skill_episode"]["runs_with_skills"] == 3
    assert ogahc["n_skills"] >= 1


def test_quick_run_writes_every_output(quick):
    out, summary = quick
    names = {"multitask_runs.csv", "multitask_episodes.csv", "multitask.json", "figure4.png", "figure4_curves.png"}
    # no temporary files left behind; .tasks keeps the finished runs for --resume
    assert {p.name for p in out.iterdir()} - {".tasks"} == names
    assert sorted(p.rsplit("/", 1)[-1] for p in summary["outputs"]) == sorted(names)
    assert (out / "figure4.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    p = summary["parameters"]
    n_settings = len(settings(p["rhos"], p["t_os"], p["ms"]))
    runs = _read(out / "multitask_runs.csv")
    episodes = _read(out / "multitask_episodes.csv")
    assert len(runs) == n_settings * p["runs"] == len(summary["settings"]) * 3
    assert len(episodes) == len(runs) * p["episodes"]
    # the per-run average is the mean of its episodes
    first = [float(r["reward"]) for r in episodes[:p["episodes"]]]
    assert float(runs[0]["mean_reward"]) == pytest.approx(np.mean(first))
    assert summary["seed"] == 0 and summary["timing"]["workers"] == 2
    assert set(summary["curves"]) == {e["label"] for e in summary["settings"]}


def test_settings_are_independent_of_workers_and_of_the_sweep(quick):
    """Run r of a setting depends on (seed, r, setting) only: rerun two settings in-process."""
    out, summary = quick
    again = multitask_experiment(quick=True, episodes=summary["parameters"]["episodes"], rhos=(), t_os=(),
                                 ms=(), workers=1, progress=False)
    rows = {(r["strategy"], int(r["run"])): r for r in _read(out / "multitask_runs.csv")}
    for e in again["settings"]:
        assert e["reward"]["mean"] == pytest.approx(np.mean(
            [float(rows[(e["strategy"], i)]["mean_reward"]) for i in range(3)]), abs=0, rel=1e-15)


# -- determinism per seed --------------------------------------------------------------------------
@pytest.mark.parametrize("strategy,value", [("ogahc", 0), ("offline", 5000), ("lgp", 5)])
def test_a_task_is_deterministic_per_seed(strategy, value):
    seqs = task_seeds(0, 2)
    task = {"strategy": strategy, "value": value, "run": 0, "seq": seqs[0], "episodes": 8}
    a, b = multitask_task(task), multitask_task(dict(task))
    for key in ("rewards", "lengths", "tasks", "n_skills"):
        assert np.array_equal(a[key], b[key])
    assert {k: v for k, v in a["row"].items() if k != "seconds"} == {
        k: v for k, v in b["row"].items() if k != "seconds"}
    other = multitask_task({**task, "run": 1, "seq": seqs[1]})
    assert other["row"]["seed"] != a["row"]["seed"]
    assert not np.array_equal(other["tasks"], a["tasks"])


def test_settings_of_one_run_get_different_seeds():
    seq = task_seeds(0, 1)[0]
    seeds = {multitask_task({"strategy": s, "value": v, "run": 0, "seq": seq, "episodes": 1})["row"]["seed"]
             for s, v in [("none", None), ("predefined", None), ("ogahc", 10), ("lgp", 10), ("offline", 10000)]}
    assert len(seeds) == 5


# -- pieces ------------------------------------------------------------------------------------------
def test_the_full_grid_is_figure_4s():
    sweep = settings()
    assert len(sweep) == 2 + len(RHOS) + len(T_OS) + len(MS) == 24
    assert [v for s, v in sweep if s == "ogahc"] == [0, 1, 2, 4, 6, 10, 15, 20, 30]
    assert [v for s, v in sweep if s == "lgp"] == [1, 2, 5, 10, 15, 20, 30]
    assert [v for s, v in sweep if s == "offline"] == [5000, 10000, 20000, 30000, 40000, 50000]


def test_episode_bookkeeping():
    lengths = np.array([10, 5, 7])
    assert [_episode_of(s, lengths) for s in (None, 0, 1, 10, 11, 15, 16, 22)] == [None, 0, 1, 1, 2, 2, 3, 3]
    assert _final_skills_episode(np.array([0, 0, 0])) is None
    assert _final_skills_episode(np.array([8, 8, 8])) == 1
    assert _final_skills_episode(np.array([0, 2, 4, 4, 3, 4, 4])) == 6


def test_figures_from_the_summary(quick):
    _, summary = quick
    for fig in (plot_figure4(summary), plot_learning_curves(summary)):
        assert fig.axes
        import matplotlib.pyplot as plt

        plt.close(fig)


def test_registered_and_bad_arguments(tmp_path, capsys):
    assert get_experiment("multitask").__name__ == "ogahc_nx.experiments.figure4"
    assert main(["experiment", "multitask", "--out", str(tmp_path), "--runs", "0"]) == 2
    assert "runs must be a positive int" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["experiment", "multitask", "--out", str(tmp_path), "--rho", "1,x"])
    assert "comma-separated number list" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_slip_is_a_parameter_of_the_sweep(tmp_path, capsys):
    out = tmp_path / "slip"
    rc = main(["experiment", "multitask", "--runs", "2", "--episodes", "5", "--rho", "", "--t-o", "", "--m", "",
               "--slip", "0.25", "--out", str(out), "--workers", "1", "--no-progress"])
    assert rc == 0
    with open(out / "multitask.json", encoding="utf-8") as f:
        slippery = json.load(f)
    assert slippery["parameters"]["slip"] == 0.25
    plain = multitask_experiment(runs=2, episodes=5, rhos=(), t_os=(), ms=(), workers=1, progress=False)
    assert plain["parameters"]["slip"] == 0.0
    # the same agent seeds, a different maze: different runs
    assert _entry(slippery, "none")["reward"]["mean"] != _entry(plain, "none")["reward"]["mean"]
    assert len(_read(out / "multitask_runs.csv")) == 4
    assert main(["experiment", "multitask", "--out", str(tmp_path / "bad"), "--slip", "1.5"]) == 2
    assert "slip must be a probability" in capsys.readouterr().err


def test_slip_sensitivity_plot(quick):
    from ogahc_nx.experiments.figure4 import plot_slip_sensitivity

    _, summary = quick
    other = json.loads(json.dumps(summary))
    other["parameters"]["slip"] = 0.2
    fig = plot_slip_sensitivity([summary, other])
    handles, labels = fig.axes[0].get_legend_handles_labels()
    ours = {label: h for h, label in zip(handles, labels) if label.endswith("(ours)")}
    assert set(ours) == {"none (ours)", "predefined (ours)", "ogahc rho=10 (ours)"}
    assert all(list(h.lines[0].get_xdata()) == [0.0, 0.2] for h in ours.values())
    assert {"none (paper)", "predefined (paper)", "ogahc rho=10 (paper)"} <= set(labels)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_titles_count_the_runs_of_a_merged_sweep():
    from ogahc_nx.experiments.figure4_plots import _runs

    summary = {"parameters": {"runs": 15}, "settings": [{"reward": {"n": 15}}, {"reward": {"n": 3}}]}
    assert _runs(summary) == "3–15"
    summary["settings"][1]["reward"]["n"] = 15
    assert _runs(summary) == "15"


def test_a_bad_option_is_a_user_error_and_a_bug_shows_its_traceback(tmp_path, capsys, monkeypatch):
    import ogahc_nx.experiments.figure4 as figure4

    assert main(["experiment", "multitask", "--out", str(tmp_path), "--slip", "2"]) == 2
    err = capsys.readouterr().err
    assert "slip must be a probability in [0, 1], got 2.0" in err and err.count("\n") == 1

    def broken(args):
        raise ValueError("an error inside the library")

    monkeypatch.setattr(figure4, "run", broken)
    assert main(["experiment", "multitask", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "internal error (ValueError)" in err


def test_a_setting_far_below_the_others_is_marked_off_the_scale():
    import json
    from pathlib import Path

    import matplotlib.pyplot as plt

    from ogahc_nx.experiments.figure4 import plot_figure4

    path = Path(__file__).resolve().parent.parent / "notebooks/data/figure4_reduced/multitask.json"
    summary = json.loads(path.read_text())
    fig = plot_figure4(summary)
    ax = fig.axes[0]
    worst = min(summary["settings"], key=lambda e: e["reward"]["mean"])
    assert worst["gain_share"] < -1
    assert ax.get_ylim()[0] > worst["reward"]["mean"]  # not drawn to scale...
    assert any("off the scale" in t.get_text() and worst["label"] in t.get_text() for t in ax.texts)  # ...but said
    plt.close(fig)
