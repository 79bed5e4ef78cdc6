"""Tests of ogahc_nx.analysis.pipeline: parameters checked once, at the boundary."""
import networkx as nx
import numpy as np
import pytest

import ogahc_nx as ox
from ogahc_nx.analysis import analyse_transitions, check_parameters, pipeline, run_analysis
from ogahc_nx.commands import analyse as analyse_command
from ogahc_nx.errors import ParameterError

from cli_helpers import run_cli

MOVES = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]


@pytest.mark.parametrize("kwargs, match", [
    ({"criterion": "x"}, "unknown criterion"),
    ({"weights": "x"}, "unknown weight scheme"),
    ({"psi": -0.1, "n_clusters": 2}, "exactly one of psi"),
    ({"psi": "a"}, "psi must be a real number"),
    ({"psi": float("nan")}, "psi must not be NaN"),
    ({"n_clusters": 0}, "n_clusters must be >= 1"),
    ({"rho": -1}, "rho must be a finite number"),
    ({"online_every": 0}, "online_every must be a positive int"),
    ({"online_every": 5, "n_clusters": 2}, "cannot be used with online_every"),
    ({"betweenness_k": -1}, "betweenness_k must be a non-negative int"),
    ({"tolerance": True}, "tolerance must be a non-negative int"),
])
def test_bad_parameters_are_parameter_errors(kwargs, match):
    with pytest.raises(ox.ParameterError, match=match):
        check_parameters(**kwargs)
    with pytest.raises(ox.ParameterError, match=match):
        analyse_transitions(MOVES, **kwargs)


@pytest.mark.parametrize("transitions, kwargs, match", [
    (nx.DiGraph(), {"online_every": 5}, "online_every needs the transitions"),
    (np.zeros(3, dtype=np.int64), {}, "shape"),
    ([], {}, "no transitions to analyse"),
])
def test_bad_transitions_are_parameter_errors(transitions, kwargs, match):
    with pytest.raises(ox.ParameterError, match=match):
        analyse_transitions(transitions, **kwargs)


def test_defaults_are_filled_in():
    assert check_parameters() == {
        "criterion": "ncut", "weights": None, "psi": "auto", "n_clusters": None, "rho": 0,
        "online_every": None, "betweenness_k": None, "seed": None, "tolerance": 1,
        "terminal": "attach",
        "engine": "auto", "nx_backend": None, "refine": False, "compare": None,
    }
    online = check_parameters(online_every=10, rho=0.5)
    assert (online["psi"], online["rho"]) == (-0.075, 0.5)


def test_run_analysis_is_analyse_transitions_with_checked_parameters():
    a = analyse_transitions(MOVES, n_clusters=2, betweenness_k=0)
    b = run_analysis(MOVES, check_parameters(n_clusters=2, betweenness_k=0))
    assert a.partition == b.partition and a.parameters == b.parameters
    assert a.bottlenecks == b.bottlenecks


def test_the_command_checks_its_options_once_before_reading(tmp_path, capsys, monkeypatch):
    calls = []
    real = pipeline.check_parameters

    def counting(**kwargs):
        calls.append(kwargs)
        return real(**kwargs)

    monkeypatch.setattr(pipeline, "check_parameters", counting)
    monkeypatch.setattr(analyse_command, "check_parameters", counting)
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,r,1\n1,r,2\n2,l,1\n1,l,0\n")
    code, _, err = run_cli(["analyse", str(log), "--no-plot", "--out", str(tmp_path / "o")],
                           capsys)
    assert code == 0, err
    assert len(calls) == 1
    # a bad combination of options fails before the (missing) file is read
    code, _, err = run_cli(["analyse", str(tmp_path / "missing.csv"), "--psi", "-0.1",
                            "--n-clusters", "2", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "exactly one of psi" in err and "missing.csv" not in err


def test_terminal_states_are_attached_and_are_no_boundary():
    # two rooms {0,1,2} and {3,4,5}, each entering the shared goal "G" (terminal) often
    rooms = [(0, 1, 2), (3, 4, 5)]
    moves = [(u, v, v) for r in rooms for u in r for v in r if u != v]
    into_goal = [(u, "g", 9) for u in (0, 1, 2, 3, 4, 5)] * 3 + [(2, "g", 9)]
    glued = analyse_transitions(moves + into_goal, psi=-0.5, betweenness_k=0, terminal="cluster",
                                terminal_states={9})
    assert len(glued.partition) == 1
    result = analyse_transitions(moves + into_goal, psi=-0.5, betweenness_k=0, terminal_states={9})
    assert result.partition == [frozenset({0, 1, 2, 9}), frozenset({3, 4, 5})]
    assert result.bottlenecks == {}  # the rooms only meet in the goal: no door
    assert result.parameters["terminal"] == "attach" and result.terminal_states == {9}
    with pytest.raises(ox.errors.ParameterError, match="terminal must be one of"):
        analyse_transitions(moves, terminal="drop")
def test_engine_and_backend_are_checked_and_do_not_change_the_results():
    with pytest.raises(ParameterError, match="unknown engine"):
        check_parameters(engine="gpu")
    with pytest.raises(ParameterError, match="nx_backend: NetworkX backend 'nope' is not installed"):
        check_parameters(nx_backend="nope")
    a = analyse_transitions(MOVES, n_clusters=2, engine="python")
    b = analyse_transitions(MOVES, n_clusters=2, engine="auto", nx_backend="networkx")
    assert a.partition == b.partition and a.parameters == b.parameters
    assert a.betweenness == b.betweenness
