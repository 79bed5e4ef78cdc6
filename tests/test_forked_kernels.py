"""The test run's notebook kernels, forked from a preloaded server, behave as fresh ones."""
import os
import time

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
forked_kernels = pytest.importorskip("forked_kernels")

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="forked kernels need os.fork")


@pytest.fixture(scope="module")
def kernel_path(tmp_path_factory):
    """A JUPYTER_PATH entry with the forked kernel spec, its server running.

    The server of this pytest process's notebooks where there is one (started by the
    root conftest.py), else one of this module's own.
    """
    if forked_kernels.session_kernel_path is not None:
        yield forked_kernels.session_kernel_path
        return
    directory = tmp_path_factory.mktemp("kernels")
    stop = forked_kernels.start_server(str(directory))
    yield str(directory)
    stop()


def run(cells, kernel_path, monkeypatch, tmp_path, kernel=forked_kernels.KERNEL_NAME, **kwargs):
    monkeypatch.setenv("JUPYTER_PATH", kernel_path)
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
    nbclient.NotebookClient(nb, kernel_name=kernel, timeout=60, **kwargs).execute(cwd=str(tmp_path))
    return nb


def text(cell):
    return "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")


PROBE = ["import os, sys\nprint(os.getcwd())\nprint(os.environ.get('OGAHC_NX_PROBE'))",
         "%matplotlib inline\nimport matplotlib.pyplot as plt\nplt.plot([1, 2])\nplt.show()",
         "import numpy as np\nprint(np.random.random())",
         "print('x' in dir())\nx = 1"]


def test_a_forked_kernel_starts_where_and_as_a_fresh_one(kernel_path, monkeypatch, tmp_path):
    monkeypatch.setenv("OGAHC_NX_PROBE", "seen")
    first, second = (run(PROBE, kernel_path, monkeypatch, tmp_path) for _ in range(2))
    fresh = run(PROBE, kernel_path, monkeypatch, tmp_path, kernel="python3")
    for nb in (first, second, fresh):
        assert text(nb.cells[0]).split() == [str(tmp_path), "seen"]
        # the figure is drawn by the inline backend, as a PNG
        assert [sorted(o.get("data", {})) for o in nb.cells[1].outputs] == [["image/png", "text/plain"]]
        assert text(nb.cells[3]) == "False\n"  # nothing of an earlier kernel is defined
    assert text(first.cells[2]) != text(second.cells[2])  # NumPy's global generator reseeded


def test_a_failing_cell_fails_its_notebook(kernel_path, monkeypatch, tmp_path):
    with pytest.raises(nbclient.exceptions.CellExecutionError, match="ZeroDivisionError"):
        run(["x = 1", "1 / 0"], kernel_path, monkeypatch, tmp_path)


def test_a_killed_relay_takes_its_kernel_with_it(kernel_path, monkeypatch):
    monkeypatch.setenv("JUPYTER_PATH", kernel_path)
    from jupyter_client.manager import KernelManager

    km = KernelManager(kernel_name=forked_kernels.KERNEL_NAME)
    km.start_kernel()
    kc = km.client()
    kc.start_channels()
    outputs = []
    try:
        kc.wait_for_ready(timeout=60)
        reply = kc.execute_interactive("import os; print(os.getpid())", timeout=30,
                                       output_hook=lambda msg: outputs.append(msg))
        assert reply["content"]["status"] == "ok"
    finally:
        kc.stop_channels()
    pid = int(next(m["content"]["text"] for m in outputs if m["msg_type"] == "stream"))
    assert _alive(pid)
    km.shutdown_kernel(now=True)  # SIGKILL to the relay, which cannot forward it
    km.context.destroy()
    deadline = time.monotonic() + 10
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(pid)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_without_the_server_the_relay_starts_a_kernel_itself(monkeypatch, tmp_path):
    forked_kernels.write_kernel_spec(str(tmp_path), str(tmp_path / "no-server"))
    nb = run(["print(6 * 7)"], str(tmp_path), monkeypatch, tmp_path)
    assert text(nb.cells[0]) == "42\n"
