"""The compact update history of OGAHC: one label array per update over a shared state index.

OGAHC's sample transition graph only grows, so the states known at any update are a
prefix of one list of states in the order they were first seen. A record keeps the
cluster label of each state of that prefix (the smallest unsigned integer type that
holds them; an update that leaves the partition as it was shares the previous array)
and builds its partition only when asked. At 10⁴ states that is 10–40 kB per update
instead of a list of frozensets; a state file holds the state list once and each label
array as base64.
"""
import base64
import math
from numbers import Real

import numpy as np

from .errors import StateFileError
from .validation import check_arguments

__all__ = ["UpdateRecord", "StateIndex", "check_history_limit"]


class UpdateRecord:
    """One OGAHC update: transitions seen so far, the partition, and the seconds taken.

    ``UpdateRecord(n_transitions, partition, seconds)`` keeps the partition given;
    the records of :attr:`ogahc_nx.OGAHC.history` keep only cluster labels and build
    :attr:`partition` (a new list of frozensets, in the order the update returned it)
    each time it is read. Records are read-only and compare by their three fields.

    Attributes
    ----------
    n_transitions : int
    partition : list of frozenset
    seconds : float
    n_clusters : int
    n_states : int
        The states the partition covers.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> c = ox.OGAHC(rho=0, psi=-0.5)
    >>> _ = c.update([(0, 0, 1), (1, 0, 0)])
    >>> record = c.history[0]
    >>> record.n_transitions, record.partition, record.n_clusters
    (2, [frozenset({0, 1})], 1)
    """

    __slots__ = ("n_transitions", "seconds", "n_clusters", "n_states", "_partition", "_states",
                 "_labels")

    def __init__(self, n_transitions, partition, seconds):
        partition = list(partition)
        self._set(n_transitions, seconds, len(partition), sum(len(c) for c in partition),
                  partition, None, None)

    @classmethod
    def from_labels(cls, n_transitions, states, labels, n_clusters, seconds):
        """A record whose partition is ``states[i]`` in cluster ``labels[i]`` (a prefix of states)."""
        self = object.__new__(cls)
        self._set(n_transitions, seconds, n_clusters, len(labels), None, states, labels)
        return self

    def _set(self, n_transitions, seconds, n_clusters, n_states, partition, states, labels):
        for name, value in [("n_transitions", n_transitions), ("seconds", seconds),
                            ("n_clusters", n_clusters), ("n_states", n_states),
                            ("_partition", partition), ("_states", states), ("_labels", labels)]:
            object.__setattr__(self, name, value)

    def __setattr__(self, name, value):
        raise AttributeError(f"UpdateRecord is read-only (cannot set {name!r})")

    def __reduce__(self):  # pickle and copy: the slots, set past __setattr__
        return _rebuild, tuple(getattr(self, name) for name in self.__slots__)

    @property
    def partition(self):
        if self._partition is not None:
            return self._partition
        clusters = [[] for _ in range(self.n_clusters)]
        for v, k in zip(self._states, self._labels.tolist()):
            clusters[k].append(v)
        return [frozenset(c) for c in clusters]

    @property
    def labels(self):
        """The label array of a compact record (None for a record built from a partition)."""
        return self._labels

    def __eq__(self, other):
        if not isinstance(other, UpdateRecord):
            return NotImplemented
        return ((self.n_transitions, self.seconds, self.n_clusters, self.n_states)
                == (other.n_transitions, other.seconds, other.n_clusters, other.n_states)
                and self.partition == other.partition)

    __hash__ = None

    def __repr__(self):
        return (f"UpdateRecord(n_transitions={self.n_transitions}, n_clusters={self.n_clusters}, "
                f"n_states={self.n_states}, seconds={self.seconds!r})")


def _rebuild(*values):
    record = object.__new__(UpdateRecord)
    for name, value in zip(UpdateRecord.__slots__, values):
        object.__setattr__(record, name, value)
    return record


def check_history_limit(history):
    """``history=`` of OGAHC: None (keep all), 0 (keep none) or a positive int (keep the last).

    Examples
    --------
    >>> from ogahc_nx.history import check_history_limit
    >>> check_history_limit(10), check_history_limit(None)
    (10, None)
    """
    return check_arguments("OGAHC", history=history)["history"]


def _label_dtype(n_clusters):
    for dtype in (np.uint8, np.uint16, np.uint32):
        if n_clusters <= np.iinfo(dtype).max + 1:
            return np.dtype(dtype)
    return np.dtype(np.uint64)


class StateIndex:
    """The states in the order they were first seen, and each one's position.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.history import StateIndex
    >>> index = StateIndex()
    >>> index.extend(ox.transition_graph([(0, "r", 1), (1, "r", 2)]))
    >>> record = index.record(2, [frozenset({0, 1}), frozenset({2})], 0.01)
    >>> record.labels, record.partition
    (array([0, 0, 1], dtype=uint8), [frozenset({0, 1}), frozenset({2})])
    """

    def __init__(self, states=()):
        self.states = list(states)
        self.position = {v: i for i, v in enumerate(self.states)}
        if len(self.position) != len(self.states):
            raise StateFileError("the saved history lists a state twice")

    def extend(self, G):
        """Append the nodes of ``G`` not yet indexed, in ``G``'s node order."""
        position, states = self.position, self.states
        if len(states) >= G.number_of_nodes():
            return  # the graph only grows (a state not indexed makes a plain record)
        for v in G:
            if v not in position:
                position[v] = len(states)
                states.append(v)

    def record(self, n_transitions, partition, seconds, previous=None):
        """The compact record of ``partition`` (or a plain one if it is not a prefix's partition)."""
        position, n = self.position, len(self.states)
        labels = np.full(n, -1, dtype=np.int64)
        try:
            for k, cluster in enumerate(partition):
                labels[[position[v] for v in cluster]] = k
        except KeyError:
            return UpdateRecord(n_transitions, partition, seconds)
        covered = np.flatnonzero(labels < 0)
        m = int(covered[0]) if len(covered) else n
        if (labels[m:] >= 0).any() or sum(len(c) for c in partition) != m:
            return UpdateRecord(n_transitions, partition, seconds)
        labels = labels[:m].astype(_label_dtype(len(partition)))
        if (previous is not None and previous.labels is not None
                and previous.n_clusters == len(partition) and np.array_equal(previous.labels, labels)):
            labels = previous.labels  # an unchanged partition shares the previous array
        return UpdateRecord.from_labels(n_transitions, self.states, labels, len(partition), seconds)

    # -- state files -------------------------------------------------------------------
    def to_json(self, records, encode_value, encode_cluster):
        """The JSON form: the state list once, then per record its labels (base64)."""
        out, previous = [], None
        for r in records:
            if r.labels is None:
                labels = [encode_cluster(c) for c in r.partition]
            elif previous is not None and r.labels is previous:
                labels = None
            else:
                labels = {"dtype": r.labels.dtype.str,
                          "data": base64.b64encode(r.labels.tobytes()).decode("ascii")}
            previous = r.labels
            out.append([r.n_transitions, r.seconds, r.n_clusters, labels])
        n = max((r.n_states for r in records), default=0)
        return {"states": [encode_value(v, what="state") for v in self.states[:n]], "records": out}

    def records_from_json(self, data, decode_cluster):
        """Records of :meth:`to_json`, checked: each covers exactly the states known then."""
        records, previous = [], None
        for k, item in enumerate(data):
            where = f"history record {k + 1}"
            if not (isinstance(item, list) and len(item) == 4):
                raise StateFileError(f"{where} is not [n_transitions, seconds, n_clusters, labels]")
            n, seconds, n_clusters, labels = item
            if isinstance(labels, list):
                partition = [decode_cluster(c) for c in labels]
                labels = self._labels_of(partition, where)
            elif labels is None:
                if previous is None:
                    raise StateFileError(f"{where} repeats the labels of a record before it, but "
                                         "there is none")
                labels = previous
            else:
                labels = _decode_labels(labels, where)
            if len(labels) > len(self.states):
                raise StateFileError(f"{where} labels {len(labels)} states, but the history "
                                     f"knows only {len(self.states)}")
            n_clusters = _count(n_clusters, f"the number of clusters of {where}")
            k_used = int(labels.max()) + 1 if len(labels) else 0
            if n_clusters != k_used or (len(labels) and np.bincount(labels.astype(np.int64)).min() == 0):
                raise StateFileError(f"{where} has {n_clusters!r} clusters, but its labels do "
                                     "not name each of them")
            records.append(UpdateRecord.from_labels(
                _count(n, f"the transitions of {where}"), self.states, labels, n_clusters,
                _seconds(seconds, where)))
            previous = labels
        return records

    def _labels_of(self, partition, where):
        record = self.record(0, partition, 0.0)
        if record.labels is None:
            raise StateFileError(f"the partition of {where} does not cover exactly the states "
                                 "known at that update")
        return record.labels


def _decode_labels(data, where):
    try:
        dtype = np.dtype(data["dtype"])
        if dtype.kind != "u":
            raise TypeError
        raw = base64.b64decode(data["data"].encode("ascii"), validate=True)
        return np.frombuffer(raw, dtype=dtype)
    except (KeyError, TypeError, ValueError, AttributeError):
        raise StateFileError(f"the labels of {where} are not a base64 array of unsigned "
                             "integers") from None


def _count(n, what):
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise StateFileError(f"{what} is {n!r}, not a non-negative integer")
    return n


def _seconds(x, where):
    if isinstance(x, bool) or not isinstance(x, Real) or not math.isfinite(x) or x < 0:
        raise StateFileError(f"the seconds of {where} are {x!r}, not a non-negative number")
    return float(x)


def check_history(records, partition, n_transitions, n_updates):
    """Raise :class:`StateFileError` unless the records are a consistent OGAHC history.

    The states known only grow, the transitions only grow up to ``n_transitions``,
    each partition keeps apart what the one before it separated (Algorithm 2's
    constraints), and the last one is ``partition``.
    """
    if len(records) > n_updates:
        raise StateFileError(f"the history has {len(records)} records but the model made only "
                             f"{n_updates} updates")
    for k in range(1, len(records)):
        old, new = records[k - 1], records[k]
        where = f"history record {k + 1}"
        if new.n_states < old.n_states or new.n_transitions < old.n_transitions:
            raise StateFileError(f"{where} knows fewer states or transitions than the record "
                                 "before it")
        a = new.labels[:old.n_states].astype(np.int64)
        b = old.labels.astype(np.int64)
        pairs = np.unique(a * old.n_clusters + b)
        if len(pairs) != len(np.unique(a)):
            raise StateFileError(f"{where} merges states that the update before it separated "
                                 "(the consistency constraints are broken)")
    if records:
        last = records[-1]
        if last.n_transitions != n_transitions:
            raise StateFileError(f"the last history record has {last.n_transitions} transitions, "
                                 f"the model {n_transitions}")
        if set(last.partition) != set(partition):
            raise StateFileError("the last history record's partition is not the saved partition")
