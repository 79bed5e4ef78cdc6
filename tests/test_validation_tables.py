"""The argument tables of the public entry points: each rejects a bad value naming the
argument, each argument is checked once per call, and the command line names options
from the errors' data, without reading their messages."""
import argparse
import inspect
import math
import types

import pytest

import ogahc_nx as ox
import ogahc_nx._param_validation as _param_validation
import ogahc_nx.abstractions as abstractions
import ogahc_nx.cli as cli
import ogahc_nx.smoothing as smoothing
from ogahc_nx.analysis import analyse_transitions
from ogahc_nx.agents import HierarchicalAgent, SkillOption, make_discovery, run_multitask
from ogahc_nx.agents.discovery import SkillLibrary
from ogahc_nx.baselines import compare_bottlenecks
from ogahc_nx.envs import generators, graph_families
from ogahc_nx.experiments import figure1, figure2, figure4, runner, skill_kinds
from ogahc_nx.cli import cli_message, main, option_names
from ogahc_nx.errors import ParameterError, TransitionFileError
from ogahc_nx.validation import PARAMETERS
from ogahc_nx.weights import check_counts

from cli_helpers import run_cli

ROOMS = [(u, v, v) for r in ((0, 1, 2), (3, 4, 5)) for u in r for v in r if u != v]
MOVES = ROOMS + [(2, 3, 3), (3, 2, 2)]
G = ox.transition_graph(MOVES)
P = [frozenset({0, 1, 2}), frozenset({3, 4, 5})]


def _calls(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,0,1\n1,0,0\n")
    return {
        "Agglomeration": lambda **kw: ox.Agglomeration(G, **kw),
        "agglomerative_clustering": lambda **kw: ox.agglomerative_clustering(G, psi=-0.6, **kw),
        "OGAHC": lambda **kw: ox.OGAHC(**kw),
        "ogahc_partitions": lambda **kw: list(ox.ogahc_partitions(MOVES, **kw)),
        "offline_clustering": lambda **kw: ox.offline_clustering(MOVES, psi=-0.6, **kw),
        "smooth": lambda **kw: ox.smooth(G, **{"rho": 1, **kw}),
        "pseudo_counts": lambda **kw: smoothing.pseudo_counts(G, node_counts=check_counts(G),
                                                              **{"rho": 1, **kw}),
        "smoothed_weighted_edges": lambda **kw: list(smoothing.smoothed_weighted_edges(
            G, node_counts=check_counts(G), scheme="on_policy", **{"rho": 1, **kw})),
        "nearest_neighbors": lambda **kw: smoothing.nearest_neighbors(G, 0, 2, **kw),
        "refine_partition": lambda **kw: ox.refine_partition(G, P, **kw),
        "betweenness_bottlenecks": lambda **kw: ox.betweenness_bottlenecks(G, **kw),
        "compare_bottlenecks": lambda **kw: compare_bottlenecks(G, P, **kw),
        "skill_prototypes": lambda **kw: ox.skill_prototypes(G, P, **kw),
        "LocalGraphPartitioning": lambda **kw: ox.LocalGraphPartitioning(**kw),
        "read_transitions": lambda **kw: ox.read_transitions(log, **kw),
        "analyse_transitions": lambda **kw: analyse_transitions(MOVES, **kw),
        "record_environment": _record,
        "SkillLibrary": lambda **kw: SkillLibrary(**kw),
        "OGAHCDiscovery": lambda **kw: make_discovery("ogahc", kw),
        "OfflineClustering": lambda **kw: make_discovery("offline", kw),
        "HierarchicalAgent": lambda **kw: HierarchicalAgent(**{"n_states": 3, "n_actions": 2, **kw}),
        "HierarchicalAgent.run_episode": lambda **kw: HierarchicalAgent(3, 2).run_episode(
            lambda s, a: s, 0, 0, 1, **kw),
        "SkillOption": lambda **kw: SkillOption("k", None, **{"n_states": 3, "n_actions": 2, **kw}),
        "run_multitask": lambda **kw: run_multitask("none", **kw),
        "cluster_grid": lambda **kw: generators.cluster_grid(**{"size": 3, "n_clusters": 2, **kw}),
        "experiment": _experiment_command,
        "linkage_experiment": lambda **kw: figure1.linkage_experiment(quick=True, **kw),
        "online_experiment": lambda **kw: figure2.online_experiment(quick=True, **kw),
        "multitask_experiment": lambda **kw: figure4.multitask_experiment(quick=True, **kw),
        "skill_kinds_experiment": lambda **kw: skill_kinds.skill_kinds_experiment(**kw),
        "task_seeds": lambda **kw: runner.task_seeds(**{"seed": 0, "n_tasks": 2, **kw}),
        "make_executor": _make_executor,
        "FourRoomMaze": lambda **kw: ox.envs.FourRoomMaze(**kw),
        "ClusterGridMDP": lambda **kw: ox.envs.ClusterGridMDP(**{"size": 3, "n_clusters": 2, **kw}),
        "ContinuousRooms": lambda **kw: ox.envs.ContinuousRooms(**kw),
        "ContinuousRooms.random_walk": lambda **kw: ox.envs.ContinuousRooms().random_walk(
            **{"n_steps": 5, **kw}),
        "epsilon_schedule": lambda **kw: ox.envs.epsilon_schedule(**{"n": 3, **kw}),
        "KMeansAbstraction": lambda **kw: ox.KMeansAbstraction(**{"n_states": 2, **kw}),
        "community_partition": lambda **kw: ox.community_partition(G, **kw),
        "draw_online": _draw_online,
        "cluster_with_terminal_states": lambda **kw: ox.cluster_with_terminal_states(
            G, [5], n_clusters=2, **kw),
        "abstract_transitions": lambda **kw: abstractions.abstract_transitions(MOVES, **kw),
        "TransitionRecorder": _recorder,
        "draw_dendrogram": _draw_dendrogram,
        **{name: getattr(graph_families, name) for name in (
            "rooms_with_doors", "hierarchical_rooms", "open_grid", "torus_walk", "towers_of_hanoi",
            "ring_of_cliques", "planted_partition_walk", "cluster_grid_walk", "four_room_walk")},
    }


def _record(**kw):
    pytest.importorskip("gymnasium")
    from ogahc_nx.analysis.recording import record_environment

    return record_environment("FrozenLake-v1", kw.pop("steps", 10), **kw)


def _experiment_command(**kw):
    from ogahc_nx.commands.experiment import _runner

    args = argparse.Namespace(**{"n_mdps": None, "workers": None, "n_transitions": None,
                                 "seed": 0, "experiment": "linkage", **kw})
    _runner(types.SimpleNamespace(run=lambda args: pytest.fail("ran with a bad option")))(args)


def _make_executor(**kw):
    with runner.make_executor(**kw):
        pytest.fail("made an executor with a bad option")


def _recorder(**kw):
    gym = pytest.importorskip("gymnasium")
    from ogahc_nx.recorder import TransitionRecorder

    TransitionRecorder(gym.make("FrozenLake-v1"), **kw)


def _draw_online(**kw):
    pytest.importorskip("matplotlib")
    from ogahc_nx.draw import draw_online

    draw_online([types.SimpleNamespace(partition=[{1}])], **kw)


def _draw_dendrogram(**kw):
    pytest.importorskip("matplotlib")
    from ogahc_nx.draw import draw_dendrogram

    agg = ox.Agglomeration(G)
    agg.run()
    draw_dendrogram(agg.linkage_matrix(), **kw)


def _bad_values(constraints):
    """A value of another type and, where there is one, an out-of-range number."""
    allowed = [_param_validation._constraint(c) for c in constraints]
    values = ["nope"] + [v for v in (-1, 0, 1, 2.5, -0.5, math.nan, 1.5) if not isinstance(v, str)]
    bad = [v for v in values if not any(c.is_satisfied_by(v) for c in allowed)]
    numbers = [v for v in bad if not isinstance(v, str)]
    return bad[:1] + numbers[:1]


CASES = [(entry, name, value) for entry, table in PARAMETERS.items()
         for name, constraints in table.items() for value in _bad_values(constraints)]


def test_every_table_has_an_entry_point_here(tmp_path):
    assert set(_calls(tmp_path)) == set(PARAMETERS)


@pytest.mark.parametrize("entry, name, value", CASES, ids=[f"{e}-{n}-{v!r}" for e, n, v in CASES])
def test_each_table_rejects_a_bad_value_naming_the_argument(tmp_path, entry, name, value):
    with pytest.raises(ParameterError) as info:
        _calls(tmp_path)[entry](**{name: value})
    err = info.value
    assert err.parameter == name
    if name != "weights":  # "unknown weight scheme ..."
        assert name in str(err)
    assert isinstance(err, ox.InputError) and isinstance(err, ValueError)


def _twice(reason):
    return pytest.mark.xfail(strict=True, reason=reason)


@pytest.mark.parametrize("call", [
    lambda: ox.OGAHC(psi=-0.6, rho=0, every=10),
    lambda: ox.agglomerative_clustering(G, psi=-0.6),
    lambda: ox.offline_clustering(MOVES, m=10, psi=-0.6),
    lambda: ox.refine_partition(G, P, max_passes=3),
    lambda: ox.LocalGraphPartitioning(t_o=5),
    lambda: ox.betweenness_bottlenecks(G, k=3),
    lambda: analyse_transitions(MOVES, n_clusters=2),
    lambda: analyse_transitions(MOVES, online_every=7, rho=1),
    lambda: ox.agglomerative_clustering(G, psi=-0.6, refine=True),
    lambda: ox.smooth(G, 1, neighbors="hops"),
    lambda: list(ox.ogahc_partitions(MOVES, every=14, psi=-0.6, rho=0)),
])
def test_each_argument_is_checked_once_per_call(monkeypatch, call):
    checked = []
    original = _param_validation._checked

    def recording(constraints, values):
        checked.extend(values)
        return original(constraints, values)

    monkeypatch.setattr(_param_validation, "_checked", recording)
    call()
    assert checked, "no table was consulted"
    assert len(checked) == len(set(checked)), checked


# -- the command line: option names from the errors' data --------------------------------------

def test_parameter_errors_are_worded_with_the_options_of_the_command():
    names = option_names(cli._command_parser(cli.build_parser(), cli.build_parser().parse_args(
        ["analyse", "x.csv", "--out", "o"])))
    assert names["rho"] == "--rho" and names["dims"] == "--state-dims"
    err = ParameterError("n_clusters cannot be used with {online_every}: ...", ("n_clusters", "online_every"))
    assert str(err) == "n_clusters cannot be used with online_every: ..."
    assert cli_message(err, names) == "--n-clusters cannot be used with --online-every: ..."
    keyword = ParameterError("keep them with {self_loops=}'keep'", "self_loops")
    assert str(keyword) == "keep them with self_loops='keep'"
    assert cli_message(keyword, names) == "keep them with --self-loops 'keep'"
    both = ParameterError("{scheduler=} reads Parquet data sets, not {format=}'csv'", ("scheduler", "format"))
    assert str(both) == "scheduler= reads Parquet data sets, not format='csv'"
    assert cli_message(both, {**names, "scheduler": "--scheduler"}) == \
        "--scheduler reads Parquet data sets, not --format 'csv'"
    # an argument that no option sets keeps its name
    assert cli_message(ParameterError("t_o must be an integer >= 1, got 0", "t_o"), names) == \
        "t_o must be an integer >= 1, got 0"


@pytest.mark.parametrize("message", [
    "online_every/next_state.csv: bad",
    "log_next_state.tsv, line 2: next_state is empty",
    "column 'online_every' of next_state",
])
def test_other_messages_are_never_rewritten(message):
    names = {"next_state": "--next-state", "online_every": "--online-every"}
    assert cli_message(TransitionFileError(message, "x"), names) == f"{message}: x"
    assert cli_message(ParameterError(message), names) == message


def test_the_mapping_reads_no_message_with_regular_expressions():
    source = inspect.getsource(cli)
    assert "import re" not in source and "re.sub" not in source and "re.compile" not in source
    assert not hasattr(cli, "re")


def test_a_bad_option_is_named_by_the_option(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,r,1\n1,l,0\n")
    code, _, err = run_cli(["analyse", str(log), "--rho=-1", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and err.count("\n") == 1
    assert "error: --rho must be a finite number >= 0, got -1.0" in err  # the library's check
    code, _, err = run_cli(["analyse", str(log), "--n-clusters", "2", "--online-every", "5",
                            "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "error: --n-clusters cannot be used with --online-every: " in err


# -- experiment: only InputError is a user error ---------------------------------------------

def test_experiment_lets_a_library_value_error_through(tmp_path, capsys, monkeypatch):
    from ogahc_nx.experiments import figure1

    def broken(args):
        raise ValueError("an error inside the library")

    monkeypatch.setattr(figure1, "run", broken)
    assert main(["experiment", "linkage", "--quick", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "an error inside the library" in err
    assert "internal error (ValueError)" in err


def test_experiment_option_errors_are_input_errors(tmp_path, capsys, monkeypatch):
    from ogahc_nx.experiments import figure1

    monkeypatch.setattr(figure1, "run", lambda args: pytest.fail("ran with a bad option"))
    for argv in (["--n-mdps", "0"], ["--workers", "0"], ["--seed", "-1"]):
        assert main(["experiment", "linkage", "--quick", *argv, "--out", str(tmp_path)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and argv[0] in err and "Traceback" not in err
