r"""One run of the multi-task learning experiment of Section 5.

:func:`run_multitask` is a pure function of its arguments: it builds the maze, the
discovery strategy and the agent, runs ``n_episodes`` episodes (each of a task drawn
uniformly at random) and returns plain results. Runs share nothing, so an experiment
runner can fan ``(strategy, params, seed)`` triples out over processes.
"""
import random
import time

import numpy as np
from networkx.utils import create_py_random_state

from ..sample_graph import transition_graph
from ..validation import check_arguments
from .discovery import OGAHCDiscovery, OfflineClustering, LGPDiscovery, make_discovery
from .hierarchical import HierarchicalAgent

__all__ = ["run_multitask", "true_transition_graph"]


def true_transition_graph(env):
    """The complete transition graph of a maze's intended moves over state indices.

    Parameters
    ----------
    env : FourRoomMaze
        Anything with a ``next_state`` table of shape ``(n_states, n_actions)``.

    Returns
    -------
    networkx.DiGraph
        A sample transition graph with one observation of every ``(s, a)``.

    Examples
    --------
    >>> from ogahc_nx.envs import FourRoomMaze
    >>> from ogahc_nx.agents import true_transition_graph
    >>> G = true_transition_graph(FourRoomMaze())
    >>> G.number_of_nodes()
    488
    """
    table = np.asarray(env.next_state, dtype=np.int64)
    n, k = table.shape
    rows = np.column_stack([np.repeat(np.arange(n), k), np.tile(np.arange(k), n), table.ravel()])
    return transition_graph(rows, actions=range(k))


def run_multitask(
    strategy,
    params=None,
    seed=0,
    n_episodes=1000,
    *,
    env=None,
    gamma=0.99,
    alpha=1.0,
    beta=0.01,
    r_p=-100.0,
    q_init=0.0,
    option_init="prototype",
    max_steps=100_000,
):
    r"""One seeded run of the multi-task maze experiment (Section 5, Figure 4).

    Parameters
    ----------
    strategy : {"none", "predefined", "ogahc", "offline", "lgp"}
        The skill discovery strategy (see :func:`~ogahc_nx.agents.make_discovery`).
    params : dict, optional
        The strategy's parameters, e.g. ``{"rho": 10}``, ``{"t_o": 5}``, ``{"m": 30000}``.
        ``r_p`` is added unless given; ``actions`` is the maze's action set.
    seed : int, default 0
        Seeds the task draws, the agent's tie-breaking and the prototype option's
        terminations: equal arguments give equal results.
    n_episodes : int, default 1000
    env : FourRoomMaze, optional
        The maze (default: the packaged 23 × 23 four-room maze). Needs ``next_state``,
        ``n_states``, ``n_actions``, ``n_tasks``, ``task_start``, ``task_goal``,
        ``ground_truth``, ``encode_state``, ``decode_state`` and ``reward``; its ``slip``
        (0 if it has none) makes the moves random as in
        :meth:`~ogahc_nx.envs.FourRoomMaze.step`, with the environment's own random
        numbers seeded from ``seed``.
    gamma, alpha, beta, r_p, q_init, option_init
        The agent's settings (see :class:`~ogahc_nx.agents.HierarchicalAgent`); the
        defaults are the paper's (``option_init`` is our choice, the paper is silent).
    max_steps : int, default 100000
        Episodes longer than this are cut off (counted in ``"truncated"``).

    Returns
    -------
    dict
        ``"strategy"``, ``"params"``, ``"seed"``, ``"n_episodes"``;
        ``"episode_rewards"`` (float64 array), ``"episode_lengths"``, ``"tasks"`` and
        ``"n_skills"`` (skills at the end of each episode) as int64 arrays;
        ``"skill_events"``: ``(step, number of skills)`` after each change of the skills;
        ``"mean_reward"``, ``"total_steps"``, ``"truncated"``, ``"seconds"``, ``"slip"``; and, by
        strategy, ``"n_reclusterings"`` and ``"clusterer"`` (ogahc), ``"clustered_at"`` (offline, the step or
        None), ``"subgoals"`` and their ``"initiation_sets"`` (lgp, maze states), ``"partition"`` (ogahc, offline,
        predefined: the last partition as lists of maze states).

    Examples
    --------
    >>> from ogahc_nx.agents import run_multitask
    >>> result = run_multitask("predefined", seed=0, n_episodes=5)
    >>> result["episode_rewards"].shape, int(result["n_skills"][-1])
    ((5,), 8)
    """
    n_episodes, max_steps = check_arguments("run_multitask", n_episodes=n_episodes,
                                            max_steps=max_steps).values()
    if env is None:
        from ..envs import FourRoomMaze

        env = FourRoomMaze()
    params = dict(params or {})
    rng = create_py_random_state(seed)
    next_state = np.asarray(env.next_state, dtype=np.int64).tolist()
    n_states, n_actions, n_tasks = int(env.n_states), int(env.n_actions), int(env.n_tasks)
    starts = [int(s) for s in env.task_start]
    goals = [int(s) for s in env.task_goal]
    discovery = _discovery(strategy, params, env, r_p, n_actions, goals)
    agent = HierarchicalAgent(
        n_states, n_actions, n_tasks, gamma=gamma, alpha=alpha, beta=beta, q_init=q_init,
        option_init=option_init, seed=rng.getrandbits(64)
    )
    slip = float(getattr(env, "slip", 0.0))
    env_random = random.Random(rng.getrandbits(64)).random if slip else None
    agent.set_skills(discovery.skills)
    feed = None if strategy == "none" else discovery
    rewards = np.empty(n_episodes, dtype=np.float64)
    lengths = np.empty(n_episodes, dtype=np.int64)
    tasks = np.empty(n_episodes, dtype=np.int64)
    n_skills = np.empty(n_episodes, dtype=np.int64)
    truncated = 0
    tic = time.perf_counter()
    for episode in range(n_episodes):
        task = rng.randrange(n_tasks)
        total, steps = agent.run_episode(
            next_state, task, starts[task], goals[task], reward=float(env.reward), max_steps=max_steps, discovery=feed,
            slip=slip, env_random=env_random,
        )
        rewards[episode] = total
        lengths[episode] = steps
        tasks[episode] = task
        n_skills[episode] = len(agent.skills)
        truncated += steps >= max_steps
    seconds = time.perf_counter() - tic
    result = {
        "strategy": discovery.name,
        "params": params,
        "seed": seed,
        "n_episodes": n_episodes,
        "episode_rewards": rewards,
        "episode_lengths": lengths,
        "tasks": tasks,
        "n_skills": n_skills,
        "skill_events": list(discovery.events),
        "mean_reward": float(rewards.mean()),
        "total_steps": int(lengths.sum()),
        "truncated": int(truncated),
        "seconds": seconds,
        "slip": slip,
    }
    decode = env.decode_state
    partition = getattr(discovery, "partition", None)
    if partition is not None:
        result["partition"] = [sorted(decode(s) for s in c) for c in partition]
    if isinstance(discovery, OGAHCDiscovery):
        result["n_reclusterings"] = discovery.n_reclusterings
        result["clusterer"] = type(discovery.clusterer).__name__
    elif isinstance(discovery, OfflineClustering):
        result["clustered_at"] = discovery.clustered_at
    elif isinstance(discovery, LGPDiscovery):
        result["subgoals"] = [decode(g) for g in discovery.lgp.subgoals]
        result["initiation_sets"] = [sorted(decode(s) for s in I) for I in discovery.lgp.subgoals.values()]
    return result


def _discovery(strategy, params, env, r_p, n_actions, goals):
    if strategy == "none":
        return make_discovery("none", params)
    params = {"r_p": r_p, **params}
    if strategy == "predefined":
        encode = env.encode_state
        partition = [frozenset(encode(s) for s in room) for room in env.ground_truth]
        discovery = make_discovery(
            "predefined", params, graph=true_transition_graph(env), partition=partition, terminal_states=sorted(set(goals))
        )
        discovery.partition = partition
        return discovery
    return make_discovery(strategy, params, actions=range(n_actions))

