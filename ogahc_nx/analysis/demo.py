"""The example log shipped with the package, which ``ogahc-nx demo`` analyses.

A logged trajectory of the cluster-grid MDP :data:`DEMO_MDP` (:func:`demo_log_path`;
made by :func:`write_demo_log`); its ground truth is :func:`demo_ground_truth`.
"""
import csv
import os

__all__ = ["demo_log_path", "demo_ground_truth", "write_demo_log", "DEMO_MDP",
           "DEMO_TRAJECTORY", "DEMO_LOG", "DEMO_COLUMNS", "DEMO_ACTION_NAMES"]


#: The cluster-grid MDP of the example log (arguments of :class:`ogahc_nx.envs.ClusterGridMDP`).
DEMO_MDP = {"size": 20, "n_clusters": 7, "chi": 0.0, "seed": 0}
#: How the example log was sampled (arguments of :func:`ogahc_nx.envs.sample_trajectory`).
DEMO_TRAJECTORY = {"n": 20000, "epsilon_decay": 0.0, "seed": 1}
#: File name of the example log inside the package's ``data`` directory.
DEMO_LOG = "demo_transitions.csv"
#: The column options that read the example log.
DEMO_COLUMNS = {"state": ["x", "y"], "action": "action", "next_state": ["next_x", "next_y"]}
#: Action names of the example log, by action index of the cluster-grid MDP.
DEMO_ACTION_NAMES = ("left", "right", "down", "up")


def demo_log_path():
    """The path of the example log shipped with the package.

    A logged trajectory of the cluster-grid MDP :data:`DEMO_MDP`: 20,000 transitions of
    a uniformly random agent (:data:`DEMO_TRAJECTORY`), one row per transition with
    columns ``episode, step, x, y, action, next_x, next_y`` (states as cells
    ``(x, y)``, actions named ``left, right, down, up``). Read it with
    ``state=["x", "y"], next_state=["next_x", "next_y"]`` (:data:`DEMO_COLUMNS`).

    Examples
    --------
    >>> from ogahc_nx.analysis import DEMO_COLUMNS, demo_log_path
    >>> from ogahc_nx.io import read_transitions
    >>> G = read_transitions(demo_log_path(), **DEMO_COLUMNS)
    >>> G.number_of_nodes(), sorted(G.graph["actions"])
    (400, ['down', 'left', 'right', 'up'])
    """
    from importlib.resources import files

    return os.fspath(files("ogahc_nx") / "data" / DEMO_LOG)


def demo_ground_truth():
    """The true partition of the example log's MDP (clusters of ``(x, y)`` cells).

    Examples
    --------
    >>> from ogahc_nx.analysis import demo_ground_truth
    >>> truth = demo_ground_truth()
    >>> len(truth), sum(len(c) for c in truth)
    (7, 400)
    """
    from ..envs import ClusterGridMDP

    return ClusterGridMDP(**DEMO_MDP).ground_truth


def write_demo_log(path):
    """Write the example log (see :func:`demo_log_path`) to ``path``.

    Samples :data:`DEMO_TRAJECTORY` from ``ClusterGridMDP(**DEMO_MDP)`` with
    :func:`ogahc_nx.envs.sample_trajectory`. A new episode starts after each transition
    into the terminal cell. The output is the same on every run.

    Returns
    -------
    int
        The number of rows written.

    Examples
    --------
    >>> import filecmp, os, tempfile
    >>> from ogahc_nx.analysis import demo_log_path, write_demo_log
    >>> path = os.path.join(tempfile.mkdtemp(), "log.csv")
    >>> write_demo_log(path)
    20000
    >>> filecmp.cmp(path, demo_log_path(), shallow=False)
    True
    """
    from ..envs import ClusterGridMDP, sample_trajectory

    mdp = ClusterGridMDP(**DEMO_MDP)
    T = sample_trajectory(mdp, **DEMO_TRAJECTORY)
    size = mdp.size
    episode = step = 0
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["episode", "step", "x", "y", "action", "next_x", "next_y"])
        for s, a, s_next in T.tolist():
            x, y = divmod(s, size)
            nx_, ny_ = divmod(s_next, size)
            w.writerow([episode, step, x, y, DEMO_ACTION_NAMES[a], nx_, ny_])
            step += 1
            if s_next == mdp.terminal_index:
                episode, step = episode + 1, 0
    return len(T)
