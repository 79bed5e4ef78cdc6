"""Notebook kernels forked from a preloaded server, for the test run.

Every notebook of the test run still gets a kernel of its own: ipykernel's kernel app in
a process of its own, started by nbmake and jupyter_client as for any kernel spec. What
changes is how the process starts. Started afresh, each kernel imports ipykernel, NumPy,
SciPy, NetworkX, Matplotlib and ogahc_nx again (about 2.5 s of the 22 notebooks' run,
each). Here a server imports them once per pytest process, and each kernel is a fork of
it.

- The kernel spec (written to a temporary ``JUPYTER_PATH``) starts :func:`relay`, a
  process of the standard library only. It hands its working directory, environment and
  standard streams to the server, and stands for the kernel towards jupyter_client: it
  forwards the signals that jupyter_client sends, and exits with the kernel's exit code.
- The server (:func:`serve`) forks a supervisor per kernel. The supervisor forks the
  kernel, reports its exit to the relay, and kills it if the relay dies first.
- The kernel process takes the relay's working directory, environment and streams, then
  starts ipykernel's app exactly as ``python -m ipykernel_launcher`` does. It reseeds
  NumPy's global generator (a fresh process would not share the server's), and sets
  Matplotlib's backend from the environment, as Matplotlib does when imported afresh.

If the server cannot be reached, the relay starts the kernel the usual way
(``python -m ipykernel_launcher``), so a notebook never fails because of this module.
"""
import atexit
import gc
import json
import os
import select
import signal
import socket
import subprocess
import sys
import threading

#: Modules the server imports once for all its kernels.
PRELOAD = ("ipykernel.kernelapp", "numpy", "scipy.sparse", "scipy.sparse.linalg", "networkx",
           "matplotlib", "matplotlib.pyplot", "ogahc_nx",
           "ogahc_nx.envs", "ogahc_nx.agents", "ogahc_nx.draw", "ogahc_nx.exercises")
KERNEL_NAME = "ogahc-nx-forked"

#: The JUPYTER_PATH entry of this pytest process's running server, if it has one.
session_kernel_path = None


# -- the relay: what jupyter_client starts ----------------------------------------------
def relay(address, argv):
    """Have the server fork a kernel for ``argv``; stand for it until it exits.

    Exits with the kernel's exit code; exits (and so has the supervisor kill the kernel)
    when its own parent, the process that started the kernel, is gone. Starts the kernel
    itself if no server answers.
    """
    parent = os.getppid()
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        conn.connect(address)
        request = json.dumps({"argv": argv, "cwd": os.getcwd(), "env": dict(os.environ)}).encode()
        socket.send_fds(conn, [b"K"], [0, 1, 2])
        conn.sendall(len(request).to_bytes(8, "big") + request)
        reader = conn.makefile("r")
        pid = int(reader.readline())  # no kernel was forked before this line arrives
    except (OSError, ValueError):
        conn.close()
        os.execv(sys.executable, [sys.executable, "-m", "ipykernel_launcher", *argv])
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT):
        signal.signal(signum, lambda sig, _frame: _signal_group(pid, sig))
    while not select.select([conn], [], [], 1.0)[0]:
        if os.getppid() != parent:
            sys.exit(1)  # closing the socket makes the supervisor kill the kernel
    status = reader.readline()
    sys.exit(int(status) if status.strip() else 1)


def _signal_group(pid, signum):
    """Signal the kernel's process group (its own session), as jupyter_client does a kernel's."""
    try:
        os.killpg(pid, signum)
    except ProcessLookupError:
        pass


# -- the server: imports once, forks one supervisor per kernel ---------------------------
def serve(address):
    """Serve kernels on the Unix socket ``address`` until standard input closes.

    Returns only in a forked kernel process, with what :func:`run_kernel` needs.
    """
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(address)
    listener.listen(64)  # relays may connect while the imports below run
    for name in PRELOAD:
        try:
            __import__(name)
        except ImportError:
            pass
    # What the server imported lives as long as its kernels: out of the collector's
    # generations, a full collection in a kernel does not traverse it again.
    gc.collect()
    gc.freeze()
    signal.signal(signal.SIGCHLD, signal.SIG_IGN)  # supervisors are reaped by the system
    # It ends when the test run closes its input; its supervisors inherit this, so a
    # Ctrl-C of the test run reaches only the kernels (each in a session of its own).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    while True:
        ready, _, _ = select.select([listener, sys.stdin], [], [])
        if sys.stdin in ready and not os.read(sys.stdin.fileno(), 1024):
            listener.close()
            os._exit(0)
        if listener in ready:
            conn, _ = listener.accept()
            if os.fork() == 0:
                listener.close()
                signal.signal(signal.SIGCHLD, signal.SIG_DFL)
                return supervise(conn)
            conn.close()


def _receive_exactly(conn, n):
    data = b""
    while len(data) < n:
        chunk = conn.recv(n - len(data))
        if not chunk:
            raise EOFError("the relay closed the connection")
        data += chunk
    return data


def supervise(conn):
    """Fork the kernel of one relay; report its exit code. Returns only in the kernel.

    The kernel gets a session of its own, as jupyter_client starts kernels; when the
    relay is gone (killed, or its parent died), the kernel's whole process group is
    killed, with what the notebook started.
    """
    try:
        _, fds, _, _ = socket.recv_fds(conn, 1, 3)
        request = json.loads(_receive_exactly(conn, int.from_bytes(_receive_exactly(conn, 8), "big")))
    except (OSError, EOFError, ValueError):
        os._exit(1)
    pid = os.fork()
    if pid == 0:
        conn.close()
        os.setsid()
        return request, fds
    for fd in fds:
        os.close(fd)
    devnull = os.open(os.devnull, os.O_RDWR)  # hold none of the test run's streams open
    for fd in (0, 1, 2):
        os.dup2(devnull, fd)
    try:
        conn.sendall(f"{pid}\n".encode())
    except OSError:
        _kill_group(pid)
    exited = os.pidfd_open(pid) if hasattr(os, "pidfd_open") else None
    while True:
        ready, _, _ = select.select([conn] + ([exited] if exited is not None else []), [], [],
                                    None if exited is not None else 0.05)
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            try:
                conn.sendall(f"{os.waitstatus_to_exitcode(status)}\n".encode())
            except OSError:
                pass
            os._exit(0)
        if conn in ready and not conn.recv(1):  # the relay is gone: so is its kernel
            _kill_group(pid)


def _kill_group(pid):
    """Kill the kernel's process group (as jupyter_client kills a kernel); end the supervisor."""
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass
    os._exit(0)


def run_kernel(request, fds):
    """In the forked process: become the relay's kernel (``python -m ipykernel_launcher``)."""
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGCHLD):
        signal.signal(signum, signal.default_int_handler if signum == signal.SIGINT else signal.SIG_DFL)
    del sys.path[0]  # this script's folder; ipykernel_launcher drops its own first entry too
    if "numpy" in sys.modules:
        sys.modules["numpy"].random.seed()  # fresh entropy, as a new process has
    if "matplotlib" in sys.modules:  # what ipykernel's app and a fresh Matplotlib import do
        if not os.environ.get("MPLBACKEND"):
            os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
        sys.modules["matplotlib"].rcParams["backend"] = os.environ["MPLBACKEND"]
    argv = list(request["argv"])
    if os.environ.get("JPY_PARENT_PID"):  # read by ipykernel's app at import: in the server
        argv.append(f"--IPKernelApp.parent_handle={os.environ['JPY_PARENT_PID']}")
    sys.argv = [sys.argv[0], *argv]
    from ipykernel import kernelapp
    code = 0
    try:
        kernelapp.launch_new_instance()
    except SystemExit as exit:
        code = exit.code if isinstance(exit.code, int) else (exit.code is not None)
    # Threads are joined and the exit handlers run, as at the end of any process; the
    # interpreter's teardown of the modules the server preloaded (about 0.2 s) is skipped.
    threading._shutdown()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code)


def start_server(directory):
    """Start a server and write its kernel spec under ``directory``; return its stop function."""
    address = os.path.join(directory, "server")
    server = subprocess.Popen([sys.executable, os.path.abspath(__file__), "serve", address],
                              stdin=subprocess.PIPE)
    write_kernel_spec(directory, address)

    def stop():
        server.stdin.close()  # the server exits when its standard input closes
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
    return stop


# -- the kernel spec ------------------------------------------------------------------------
def write_kernel_spec(directory, address):
    """Write the kernel spec of :data:`KERNEL_NAME` under ``directory`` (a JUPYTER_PATH entry)."""
    spec_dir = os.path.join(directory, "kernels", KERNEL_NAME)
    os.makedirs(spec_dir, exist_ok=True)
    spec = {"argv": [sys.executable, os.path.abspath(__file__), "relay", address, "-f",
                     "{connection_file}"],
            "display_name": "Python 3 (forked from a preloaded server)", "language": "python",
            "interrupt_mode": "signal"}
    with open(os.path.join(spec_dir, "kernel.json"), "w", encoding="utf-8") as f:
        json.dump(spec, f)


if __name__ == "__main__":
    if sys.argv[1] == "relay":
        relay(sys.argv[2], sys.argv[3:])
    else:  # serve ADDRESS
        kernel = serve(sys.argv[2])
        run_kernel(*kernel)
