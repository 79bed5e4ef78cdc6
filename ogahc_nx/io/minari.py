r"""Minari data sets by id, from the local Minari store.

:func:`read_minari` loads a data set that is already on this machine
(``minari download ID`` puts it there; the store is ``MINARI_DATASETS_PATH``, by default
``~/.minari/datasets``) and builds its sample transition graph with
:func:`~ogahc_nx.io.from_episodes`: one episode at a time, so no transition ever joins the
last state of an episode to the first of the next. Nothing is downloaded.

This module needs Minari only when :func:`read_minari` is called (the ``minari`` extra:
``pip install 'ogahc_nx[minari]'``).
"""
import os

from ..errors import InputError, ParameterError
from .episodes import from_episodes

__all__ = ["read_minari", "MinariDatasetNotFound"]


class MinariDatasetNotFound(InputError, FileNotFoundError):
    """A Minari data set is not in the local store (the message says how to get it)."""


def read_minari(dataset_id, *, state_key=None, dims=None, state_fn=None, abstraction=None,
                action_abstraction="auto", self_loops=None, actions=None, one_hot=False):
    r"""The sample transition graph of a Minari data set in the local store.

    Parameters
    ----------
    dataset_id : str
        A Minari id such as ``"D4RL/pointmaze/umaze-v2"`` (with or without the version).
    state_key, dims, state_fn, abstraction, action_abstraction, self_loops, actions, one_hot
        As for :func:`~ogahc_nx.io.from_episodes`. The action set defaults to the data
        set's ``Discrete`` action space, if it has one.

    Returns
    -------
    networkx.DiGraph
        With ``G.graph["terminal_states"]`` (final states of terminated episodes) and
        ``G.graph["source"]`` (the id, the number of episodes and steps).

    Raises
    ------
    MinariDatasetNotFound
        If the data set is not in the local store; the message names
        ``minari download ID`` and the store searched.
    ImportError
        If Minari is not installed.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> ox.read_minari("no-such/dataset-v0")  # doctest: +SKIP
    Traceback (most recent call last):
    ...
    ogahc_nx.io.minari.MinariDatasetNotFound: Minari data set 'no-such/dataset-v0' is not in the local store ...
    """
    try:
        import minari
    except ImportError:
        raise ImportError("reading a Minari data set needs minari: pip install 'ogahc_nx[minari]'") from None
    if not isinstance(dataset_id, str) or not dataset_id:
        raise ParameterError(f"dataset_id must be a Minari id (a string), got {dataset_id!r}", "dataset_id")
    local = _local_ids(minari)
    wanted = dataset_id
    if wanted not in local:
        versions = sorted(i for i in local if i.rsplit("-v", 1)[0] == dataset_id)
        if versions:
            wanted = versions[-1]
        else:
            store = os.environ.get("MINARI_DATASETS_PATH") or os.path.join("~", ".minari", "datasets")
            raise MinariDatasetNotFound(
                f"Minari data set {dataset_id!r} is not in the local store ({store}); "
                f"get it with `minari download {dataset_id}` (local data sets: "
                f"{', '.join(sorted(local)) or 'none'})"
            )
    dataset = minari.load_dataset(wanted)
    if actions is None:
        space = getattr(dataset, "action_space", None)
        if type(space).__name__ == "Discrete":
            actions = range(int(space.start), int(space.start) + int(space.n))
    G = from_episodes(dataset.iterate_episodes(), state_key=state_key, dims=dims,
                      state_fn=state_fn, abstraction=abstraction,
                      action_abstraction=action_abstraction, self_loops=self_loops,
                      actions=actions, one_hot=one_hot)
    G.graph["source"] = {"minari": wanted, "episodes": int(dataset.total_episodes),
                         "steps": int(dataset.total_steps)}
    return G


def _local_ids(minari):
    try:
        return set(minari.list_local_datasets())
    except Exception as err:  # a store that cannot be read is a user problem
        raise InputError(f"cannot list the local Minari data sets: {err}") from None
