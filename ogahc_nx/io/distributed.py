r"""Counting the transitions of a partitioned Parquet data set on a Dask cluster.

The counts :math:`N(s, a, s')` of a log are a map-reduce: every file (partition) of the
data set is read and counted on a worker by the same reader as the local path
(:class:`~ogahc_nx.io.reader.TransitionReader`: same checks, same errors naming the file,
row and column), the workers send back only their distinct triples with counts, and the
client sums them. The graph is then built once, on the client: it fits one machine long
after the raw log does. Used by :func:`ogahc_nx.io.read_transitions` with ``scheduler=``.
"""
import glob
import os

import numpy as np

from ..errors import InputError, ParameterError, TransitionFileError
from .._counts import TripleCounts
from .parquet import check_file_kinds, natural_key
from .reader import TransitionReader

__all__ = ["distributed_counts", "dataset_files"]


def dataset_files(path):
    """The Parquet files of a data set given as a directory, a glob or one file.

    In natural order of their paths (see :func:`~ogahc_nx.io.parquet.natural_key`), the
    order the local reader reads them in.
    """
    path = os.fspath(path)
    if any(ch in path for ch in "*?["):
        files = sorted(glob.glob(path, recursive=True), key=natural_key)
        if not files:
            raise FileNotFoundError(2, "no file matches the pattern", path)
    elif os.path.isdir(path):
        files = sorted((os.path.join(root, name)
                        for root, _, names in os.walk(path) for name in names
                        if name.endswith((".parquet", ".pq")) and not name.startswith((".", "_"))),
                       key=natural_key)
        if not files:
            raise TransitionFileError(path, "the Parquet data set has no files")
    elif os.path.exists(path):
        files = [path]
    else:
        raise FileNotFoundError(2, "no such transition file", path)
    return files


def _count_file(path, options):
    """Worker side: the distinct decoded triples of one file and their counts.

    Returns ``(kind, s, a, t, counts)``: with ``kind == "codes"`` integer states and
    actions as int64 arrays, else lists of the decoded values; ``("error", err)`` for an
    :class:`~ogahc_nx.InputError` (a bad file), returned rather than raised so that the
    worker does not log it with a traceback: the client raises it, as one line.
    """
    try:
        return _counts_of_file(path, options)
    except InputError as err:
        return "error", err


def _counts_of_file(path, options):
    reader = TransitionReader(path, "parquet", *options)
    counted = TripleCounts(batch=16 * options[5])
    for chunk in reader.chunks():
        if len(chunk.codes):
            counted.add(chunk.codes)
    triples, weights = counted.merged()
    if reader.state_coder.identity and reader.action_coder.identity:
        return "codes", triples[:, 0], triples[:, 1], triples[:, 2], weights
    s_vals = reader.state_coder.decode_many(np.concatenate([triples[:, 0], triples[:, 2]]))
    n = len(triples)
    return ("values", s_vals[:n], list(reader.action_coder.decode_many(triples[:, 1])),
            s_vals[n:], weights)


def distributed_counts(path, scheduler, options, *, progress=False):
    """``{(s, a, s'): N}`` of a Parquet data set, counted file by file on a Dask cluster.

    Parameters
    ----------
    path : str or os.PathLike
        A directory of Parquet files, a glob, or one file.
    scheduler : str
        A Dask scheduler address, or ``"local"`` for a :class:`distributed.LocalCluster`
        on this machine (closed afterwards).
    options : tuple
        ``(state, action, next_state, reward, episode, chunk_size)`` as for the reader.
    progress : bool
        A tqdm bar over the files as they are counted.

    Returns
    -------
    dict
        In the order the local reader gives (sorted triples) when states and actions are
        integers.
    """
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ImportError("counting on a Dask cluster (scheduler=...) needs the 'distributed' "
                          "extra: pip install 'ogahc_nx[distributed]'") from None
    from tqdm.auto import tqdm

    if not isinstance(scheduler, str) or not scheduler:
        raise ParameterError(f"scheduler must be a Dask scheduler address or 'local', got {scheduler!r}", "scheduler")
    if options[4] is not None:
        raise ParameterError(
            "episode rows cannot be counted on a Dask cluster (an episode may continue in the "
            "next file); read them without scheduler="
        )
    files = dataset_files(path)
    needed = TransitionReader(files[0], "parquet", *options).needed  # arguments checked here
    check_file_kinds(files, needed)  # a worker sees one file: the kinds across files here
    cluster = None
    try:
        if scheduler == "local":
            cluster = LocalCluster(processes=True, threads_per_worker=1, dashboard_address=":0")
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler)
            except OSError as err:
                raise ParameterError(f"cannot connect to the Dask scheduler at {scheduler!r}: {err}") from None
        with client:
            futures = client.map(_count_file, files, options=options, pure=False)
            codes, values = TripleCounts(batch=1 << 22), {}
            bar = tqdm(total=len(files), desc="counting", unit="file", disable=not progress)
            try:
                for fut in as_completed(futures):
                    result = fut.result()
                    if result[0] == "error":
                        raise result[1]
                    kind, s, a, t, w = result
                    if kind == "codes":  # the client keeps about the distinct triples
                        codes.add(np.column_stack([s, a, t]), w)
                    else:
                        for key, n in zip(zip(s, a, t), w.tolist()):
                            values[key] = values.get(key, 0) + n
                    bar.update(1)
            finally:
                bar.close()
                for fut in futures:
                    fut.cancel()
    finally:
        if cluster is not None:
            cluster.close()
    triples, weights = codes.merged()
    if len(triples) and values:
        raise TransitionFileError(path, "the state or action columns hold integers in some files "
                                        "and other values in others")
    counts = {}
    if len(triples):
        counts = dict(zip(map(tuple, triples.tolist()), weights.tolist()))
    for key, n in values.items():  # files whose states or actions are not integers
        counts[key] = counts.get(key, 0) + n
    return counts
