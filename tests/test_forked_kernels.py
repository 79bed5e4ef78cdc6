"""The test run's notebook kernels, forked from a preloaded server, behave as fresh ones."""
import os
import subprocess
import sys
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


def outputs(cell):
    return [(o.output_type, sorted(o.get("data", {}))) for o in cell.outputs]


def text(cell):
    return "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")


PROBE = ["import os, sys\nprint(os.getcwd())\nprint(os.environ.get('OGAHC_NX_PROBE'))\n"
         "print('ogahc_nx' in sys.modules)",  # preloaded: in a forked kernel only
         "%matplotlib inline\nimport matplotlib.pyplot as plt\nplt.plot([1, 2])\nplt.show()",
         "import numpy as np\nprint(np.random.random())",
         "print('x' in dir())\nx = 1"]
# Matplotlib as the kernel sets it up before any magic: interactive or not, with the backend
# that the environment (MPLBACKEND) or else ipykernel chooses.
BACKEND = ("import matplotlib, matplotlib.pyplot as plt\nplt.plot([1, 2])\n"
           "print(plt.isinteractive(), matplotlib.get_backend())")


def test_a_forked_kernel_starts_where_and_as_a_fresh_one(kernel_path, monkeypatch, tmp_path):
    monkeypatch.setenv("OGAHC_NX_PROBE", "seen")
    first, second = (run(PROBE, kernel_path, monkeypatch, tmp_path) for _ in range(2))
    # the backend cell first, before the magic of the probe's cell 1
    fresh = run([BACKEND] + PROBE, kernel_path, monkeypatch, tmp_path, kernel="python3")
    forked_backend = run([BACKEND], kernel_path, monkeypatch, tmp_path)
    assert text(forked_backend.cells[0]) == text(fresh.cells[0])
    assert outputs(forked_backend.cells[0]) == outputs(fresh.cells[0])  # a figure shown or not
    fresh.cells = fresh.cells[1:]
    for nb, forked in ((first, True), (second, True), (fresh, False)):
        assert text(nb.cells[0]).split() == [str(tmp_path), "seen", str(forked)]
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
        reply = kc.execute_interactive(
            "import os, subprocess; child = subprocess.Popen(['sleep', '60']); "
            "print(os.getpid(), child.pid)", timeout=30, output_hook=outputs.append)
        assert reply["content"]["status"] == "ok"
        pid, child = map(int, next(m["content"]["text"] for m in outputs
                                   if m["msg_type"] == "stream").split())
        assert _alive(pid) and _alive(child)
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)  # SIGKILL to the relay, which cannot forward it
        km.context.destroy()
    deadline = time.monotonic() + 10
    while (_alive(pid) or _alive(child)) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(pid)
    assert not _alive(child)  # the kernel's process group went with it, as on a fresh kernel


PARENT = """
import sys, time
from jupyter_client.manager import KernelManager
km = KernelManager(kernel_name=sys.argv[1])
km.start_kernel()
kc = km.client()
kc.start_channels()
kc.wait_for_ready(timeout=60)
kc.execute_interactive("import os; print(os.getpid(), flush=True)", timeout=30,
                       output_hook=lambda m: m["msg_type"] == "stream" and print(m["content"]["text"],
                                                                                 end="", flush=True))
time.sleep(600)
"""


def test_a_kernel_ends_when_the_process_that_started_it_dies(kernel_path, monkeypatch):
    monkeypatch.setenv("JUPYTER_PATH", kernel_path)
    parent = subprocess.Popen([sys.executable, "-c", PARENT, forked_kernels.KERNEL_NAME],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        pid = int(parent.stdout.readline())
        assert _alive(pid)
    finally:
        parent.kill()  # no shutdown: the relay notices that its parent is gone
        parent.wait()
        parent.stdout.close()
    deadline = time.monotonic() + 15
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.1)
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
