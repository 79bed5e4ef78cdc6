"""A real learning agent's log shipped with the package: tabular Q-learning on FrozenLake.

Gymnasium's ``FrozenLake-v1`` on its standard 8x8 map with slippery ice (the intended
move only a third of the time), played by a tabular ε-greedy Q-learning agent that
learns while it is recorded (:data:`FROZENLAKE_AGENT`). The agent is written here (no
reinforcement-learning library is a dependency); every step is recorded by
:class:`ogahc_nx.TransitionRecorder`, whose graph is the graph of the log
(:func:`write_frozenlake_log` checks that). :func:`frozenlake_log_path` is the file,
:func:`read_frozenlake_log` its sample transition graph; notebook 10 is a project on it.
"""
import csv
import gzip
import io
import os

__all__ = ["frozenlake_log_path", "read_frozenlake_log", "write_frozenlake_log",
           "frozenlake_map", "FROZENLAKE_LOG", "FROZENLAKE_COLUMNS", "FROZENLAKE_AGENT",
           "FROZENLAKE_ACTION_NAMES"]

#: File name of the log inside the package's ``data`` directory (gzip-compressed CSV).
FROZENLAKE_LOG = "frozenlake_8x8_qlearning.csv.gz"
#: The column options that read the log (states are cells ``(row, col)``).
FROZENLAKE_COLUMNS = {"state": ["row", "col"], "action": "action",
                      "next_state": ["next_row", "next_col"]}
#: FrozenLake's action names, by action index.
FROZENLAKE_ACTION_NAMES = ("left", "down", "right", "up")
#: The agent and the run: ε-greedy Q-learning, ε falling linearly from ``epsilon_start``
#: to ``epsilon_end`` over the first ``decay_episodes`` episodes; Q starts at 0 and ties
#: between actions are broken at random. Gymnasium cuts an episode after 200 steps.
FROZENLAKE_AGENT = {"episodes": 1000, "alpha": 0.3, "gamma": 0.999, "epsilon_start": 1.0,
                    "epsilon_end": 0.02, "decay_episodes": 600, "seed": 0}


def frozenlake_map():
    """The 8x8 map of the log (Gymnasium's standard map): ``S`` start, ``H`` holes, ``G`` goal.

    Examples
    --------
    >>> from ogahc_nx.analysis.frozenlake_log import frozenlake_map
    >>> frozenlake_map()[2]
    'FFFHFFFF'
    """
    from ..envs import FROZEN_LAKE_MAPS

    return FROZEN_LAKE_MAPS["8x8"]


def frozenlake_log_path():
    """The path of the FrozenLake log shipped with the package.

    One row per step of the agent of :data:`FROZENLAKE_AGENT`, with columns
    ``episode, step, row, col, action, next_row, next_col, reward, terminated``
    (cells of the 8x8 map, row 0 at the top; actions named ``left, down, right,
    up``; ``terminated`` is 1 on the step into a hole or the goal). Read it with
    :data:`FROZENLAKE_COLUMNS`, or with :func:`read_frozenlake_log`.

    Examples
    --------
    >>> import os
    >>> from ogahc_nx.analysis.frozenlake_log import frozenlake_log_path
    >>> os.path.basename(frozenlake_log_path())
    'frozenlake_8x8_qlearning.csv.gz'
    """
    from importlib.resources import files

    return os.fspath(files("ogahc_nx") / "data" / FROZENLAKE_LOG)


def read_frozenlake_log(*, episodes=None):
    """The sample transition graph of the FrozenLake log, holes and goal marked terminal.

    Parameters
    ----------
    episodes : int, optional
        Only the first ``episodes`` episodes of the log (the agent's early, mostly
        random play); by default all of them.

    Returns
    -------
    networkx.DiGraph
        As built by :func:`ogahc_nx.transition_graph`; ``G.graph["terminal_states"]``
        holds the cells entered by a terminating step (as
        :class:`ogahc_nx.TransitionRecorder` records them).

    Examples
    --------
    >>> from ogahc_nx.analysis.frozenlake_log import read_frozenlake_log
    >>> G = read_frozenlake_log()
    >>> G.number_of_nodes(), sorted(G.graph["actions"])
    (64, ['down', 'left', 'right', 'up'])
    >>> sorted(G.graph["terminal_states"])[:3]  # the first holes, and the goal is (7, 7)
    [(2, 3), (3, 5), (4, 3)]
    """
    from ..sample_graph import transition_graph

    rows = _rows()
    if episodes is not None:
        rows = [r for r in rows if int(r["episode"]) < episodes]
    G = transition_graph(((int(r["row"]), int(r["col"])), r["action"],
                          (int(r["next_row"]), int(r["next_col"]))) for r in rows)
    G.graph["terminal_states"] = {(int(r["next_row"]), int(r["next_col"]))
                                  for r in rows if r["terminated"] == "1"}
    return G


def _rows():
    with gzip.open(frozenlake_log_path(), "rt", newline="") as f:
        return list(csv.DictReader(f))


def write_frozenlake_log(path):
    """Run the agent of :data:`FROZENLAKE_AGENT` and write its log to ``path`` (gzip CSV).

    Needs Gymnasium (the ``gym`` extra). The agent plays ``FrozenLake-v1`` (8x8,
    slippery) wrapped in :class:`ogahc_nx.TransitionRecorder`; the log is checked to
    give the recorder's graph. The CSV text is the same on every run (with the same
    Gymnasium); the gzip header carries no time stamp, but the compressed bytes may
    differ between zlib builds.

    Returns
    -------
    dict
        ``{"transitions", "episodes", "successes_last_100"}``: rows written, episodes,
        and how many of the last 100 episodes reached the goal.

    Examples
    --------
    The shipped log is reproducible (a few seconds):

    >>> import gzip, os, tempfile
    >>> from ogahc_nx.analysis.frozenlake_log import frozenlake_log_path, write_frozenlake_log
    >>> path = os.path.join(tempfile.mkdtemp(), "log.csv.gz")
    >>> write_frozenlake_log(path)
    {'transitions': 48042, 'episodes': 1000, 'successes_last_100': 37}
    >>> with gzip.open(path) as new, gzip.open(frozenlake_log_path()) as shipped:
    ...     new.read() == shipped.read()
    True
    """
    import gymnasium as gym
    import numpy as np

    from ..recorder import TransitionRecorder
    from ..sample_graph import transition_graph

    p = FROZENLAKE_AGENT
    rng = np.random.default_rng(p["seed"])
    env = TransitionRecorder(gym.make("FrozenLake-v1", map_name="8x8", is_slippery=True),
                             state_fn=lambda obs: divmod(int(obs), 8),
                             action_abstraction=lambda a: FROZENLAKE_ACTION_NAMES[int(a)])
    q = np.zeros((8, 8, 4))
    rows, wins = [], []
    for episode in range(p["episodes"]):
        share = min(1.0, episode / p["decay_episodes"])
        epsilon = p["epsilon_start"] + share * (p["epsilon_end"] - p["epsilon_start"])
        obs, _ = env.reset(seed=p["seed"] if episode == 0 else None)
        s = divmod(int(obs), 8)
        for step in range(10_000):
            if rng.random() < epsilon:
                a = int(rng.integers(4))
            else:
                best = np.flatnonzero(q[s] == q[s].max())
                a = int(best[rng.integers(len(best))])
            obs, reward, terminated, truncated, _ = env.step(a)
            s_next = divmod(int(obs), 8)
            target = reward + (0.0 if terminated else p["gamma"] * q[s_next].max())
            q[s][a] += p["alpha"] * (target - q[s][a])
            rows.append([episode, step, *s, FROZENLAKE_ACTION_NAMES[a], *s_next,
                         int(reward), int(terminated)])
            s = s_next
            if terminated or truncated:
                wins.append(reward > 0)
                break
    env.close()
    logged = transition_graph(((r[2], r[3]), r[4], (r[5], r[6])) for r in rows)
    if not (sorted(logged.edges(data="action_counts")) == sorted(env.graph.edges(data="action_counts"))):
        raise AssertionError("the log does not give the recorder's graph")  # pragma: no cover
    text = io.StringIO(newline="")
    w = csv.writer(text, lineterminator="\n")
    w.writerow(["episode", "step", "row", "col", "action", "next_row", "next_col", "reward",
                "terminated"])
    w.writerows(rows)
    with open(path, "wb") as f, gzip.GzipFile(filename="", mode="wb", fileobj=f, mtime=0,
                                             compresslevel=9) as z:
        z.write(text.getvalue().encode("utf-8"))
    return {"transitions": len(rows), "episodes": p["episodes"],
            "successes_last_100": int(sum(wins[-100:]))}
