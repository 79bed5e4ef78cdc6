"""read_transitions(DIR, scheduler=...): counting a Parquet data set on a Dask LocalCluster."""
import pytest

from ogahc_nx.errors import ParameterError
from ogahc_nx.io import TransitionFileError, read_transitions

from io_files import HEADER, assert_same_graph, random_walk, write_parquet

pytest.importorskip("pyarrow")
distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def scheduler():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        yield cluster.scheduler_address


def write_dataset(folder, rows, n_parts):
    folder.mkdir()
    size = -(-len(rows) // n_parts)
    for i in range(n_parts):
        write_parquet(folder / f"part-{i:03d}.parquet", HEADER, rows[i * size:(i + 1) * size])
    (folder / "_SUCCESS").write_text("")  # a marker file, not data
    return folder


@pytest.mark.parametrize("n_parts", [1, 3, 12])
def test_same_graph_as_the_local_reader(tmp_path, scheduler, n_parts):
    folder = write_dataset(tmp_path / "walk", random_walk(3000, seed=n_parts), n_parts)
    local = read_transitions(folder)
    G = read_transitions(folder, scheduler=scheduler, actions=[9])
    assert_same_graph(G, read_transitions(folder, actions=[9]))
    assert list(G.nodes) == list(local.nodes) and list(G.edges) == list(local.edges)
    assert_same_graph(read_transitions(str(folder / "part-*.parquet"), scheduler=scheduler), local)


def test_string_states_and_actions(tmp_path, scheduler):
    rows = [(f"s{s}", "nesw"[a], f"s{t}") for s, a, t in random_walk(800, seed=3)]
    folder = write_dataset(tmp_path / "names", rows, 4)
    assert_same_graph(read_transitions(folder, scheduler=scheduler), read_transitions(folder))


def test_a_bad_file_is_the_same_error(tmp_path, scheduler):
    rows = random_walk(300, seed=1)
    folder = write_dataset(tmp_path / "bad", rows, 3)
    write_parquet(folder / "part-001.parquet", HEADER, [(0, 1, None)] + rows[1:50])
    with pytest.raises(TransitionFileError) as local:
        read_transitions(folder)
    with pytest.raises(TransitionFileError) as remote:
        read_transitions(folder, scheduler=scheduler)
    assert str(remote.value) == str(local.value) and "part-001.parquet" in str(remote.value)


def test_argument_errors(tmp_path, scheduler):
    folder = write_dataset(tmp_path / "walk", random_walk(100, seed=0), 2)
    with pytest.raises(ParameterError, match="episode rows cannot be counted"):
        read_transitions(folder, scheduler=scheduler, episode="state")
    with pytest.raises(TransitionFileError, match="column"):
        read_transitions(folder, scheduler=scheduler, action="act")
    with pytest.raises(FileNotFoundError):
        read_transitions(str(tmp_path / "none-*.parquet"), scheduler=scheduler)
    with pytest.raises(ParameterError, match="scheduler="):
        read_transitions(folder, scheduler=scheduler, format="csv")


def test_local_cluster(tmp_path):
    folder = write_dataset(tmp_path / "walk", random_walk(200, seed=4), 2)
    assert_same_graph(read_transitions(folder, scheduler="local"), read_transitions(folder))


def test_a_bad_file_on_a_local_cluster_prints_no_worker_traceback(tmp_path, capfd):
    folder = write_dataset(tmp_path / "bad", random_walk(100, seed=2), 2)
    write_parquet(folder / "part-001.parquet", HEADER, [(0, 1, None)])
    with pytest.raises(TransitionFileError, match="part-001.parquet, row 0"):
        read_transitions(folder, scheduler="local")
    err = capfd.readouterr().err
    # no traceback of the task (a loaded machine may log Dask's own heartbeat noise)
    assert "Compute Failed" not in err and "ogahc_nx" not in err


def test_files_of_different_column_types_are_refused_on_a_cluster(tmp_path, scheduler):
    folder = tmp_path / "mix"
    folder.mkdir()
    write_parquet(folder / "part-1.parquet", HEADER, [(1.5, 0, 2.5)])
    write_parquet(folder / "part-2.parquet", HEADER, [(True, 0, False)])
    with pytest.raises(TransitionFileError, match="part-2.parquet, column 'state': holds booleans"):
        read_transitions(folder, scheduler=scheduler)
