import gc
import os
import shutil
import socket
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "tests"))


def pytest_sessionstart(session):
    config = session.config
    if (hasattr(config, "workerinput")
            or config.args_source is not config.ArgsSource.TESTPATHS):
        return  # an xdist worker, or a run of chosen tests: nothing to warm up for
    # A full run: the kernels compile into Numba's cache in the background while the
    # notebooks run (tests/warm_kernels.py), instead of in each test worker on first use.
    warm = subprocess.Popen([sys.executable, os.path.join(os.path.dirname(__file__), "tests",
                                                          "warm_kernels.py")])
    config.add_cleanup(lambda: (warm.kill(), warm.wait()))  # long done, unless interrupted


def pytest_collection_finish(session):
    # The collected items, modules and fixtures live until the session ends: moved out of
    # the garbage collector's generations, they are not traversed again by every full
    # collection the tests trigger (the collector's time in the suite: a quarter less).
    gc.collect()
    gc.freeze()
    _fork_notebook_kernels(session)


def _fork_notebook_kernels(session):
    """Run this process's notebooks on kernels forked from a preloaded server.

    See tests/forked_kernels.py. Skipped where nothing here runs notebooks (the xdist
    controller, runs without them), where a kernel was chosen with ``--nbmake-kernel``,
    and where Unix sockets cannot pass file descriptors.
    """
    config = session.config
    option = config.option
    if (not getattr(option, "nbmake", False) or getattr(option, "nbmake_kernel", None)
            or option.collectonly or not hasattr(socket, "send_fds") or not hasattr(os, "fork")):
        return
    if getattr(option, "numprocesses", None) and not hasattr(config, "workerinput"):
        return  # the xdist controller: its workers run the notebooks
    if not any(getattr(item, "nbmake", False) for item in session.items):
        return
    import forked_kernels

    directory = tempfile.mkdtemp(prefix="ogahc-nx-kernels-")
    stop = forked_kernels.start_server(directory)
    os.environ["JUPYTER_PATH"] = os.pathsep.join(
        [directory] + [p for p in os.environ.get("JUPYTER_PATH", "").split(os.pathsep) if p])
    option.nbmake_kernel = forked_kernels.KERNEL_NAME
    forked_kernels.session_kernel_path = directory
    config.add_cleanup(lambda: (stop(), shutil.rmtree(directory, ignore_errors=True)))


try:
    from hypothesis import settings
except ImportError:  # the property tests skip without Hypothesis
    pass
else:
    # The same examples on every run (a test cannot pass or fail by chance, and no example
    # database is read or written); no per-example deadline on a shared, noisy machine.
    settings.register_profile("ogahc_nx", derandomize=True, database=None, deadline=None,
                              print_blob=True)
    settings.load_profile("ogahc_nx")
