"""Writing an analysis: CSV tables, ``summary.json`` and plots, all or nothing."""
import csv
import glob
import json
import math
import os
import time
from pathlib import Path

from ..atomic import check_inputs_kept, staged_files
from ..errors import ParameterError
from ..partitions import canonical_order
from . import plots
from .summary import summary_dict

__all__ = ["write_outputs", "check_output_dir", "OUTPUT_FILES"]


#: Every file :func:`write_outputs` may write; nothing else in the directory is touched.
OUTPUT_FILES = (
    "partition.csv", "bottlenecks.csv", "betweenness.csv", "online.csv",
    "summary.json", "partition.png", "clusters.png", "online.png", "profile.png",
)


def write_outputs(result, out_dir, *, plot=True, title=None):
    """Write an analysis to ``out_dir``: CSV tables, ``summary.json`` and plots.

    Files (see :data:`OUTPUT_FILES`):

    * ``partition.csv``: one row per state, the state's column(s) and ``cluster``;
    * ``bottlenecks.csv``: one row per boundary state of each connected cluster pair:
      ``cluster_i, cluster_j``, the state, and the ``cluster`` it is in;
    * ``betweenness.csv``: the betweenness maxima, best first: ``rank``, the state,
      ``score``, ``cluster``, ``is_boundary``, ``distance_to_boundary`` (hops; empty if
      no boundary is reachable), and with a ground truth ``is_true``,
      ``distance_to_true``;
    * ``online.csv`` (online analysis only): one row per OGAHC update;
    * ``summary.json``: counts, parameters, comparison, timings, package version;
    * ``partition.png``, ``clusters.png`` (the cluster graph,
      :func:`ogahc_nx.draw.draw_cluster_graph`), offline ``profile.png`` (clusters and
      door ratio against ψ with the chosen stop, :func:`ogahc_nx.draw.draw_profile`)
      and, online, ``online.png`` (unless ``plot=False``).

    ``docs/outputs.md`` explains every file, column and summary field.

    The files are first written to a staging directory inside ``out_dir`` and only
    moved into place once all of them are complete; if moving them fails, the files of
    the previous run are put back, so an error never leaves half-written or mixed
    outputs, and a kill during the move is completed by the next run
    (:func:`ogahc_nx.atomic.staged_files`; ``summary.json`` is moved last, so when it is
    there, the files beside it are its run's). An existing ``out_dir`` may hold other
    files (``out_dir`` may be ``"."``): only the files above are replaced, and those of
    them this run does not write (e.g. ``online.csv`` of an earlier online run, or the
    plots with ``plot=False``) are removed if the earlier ``summary.json`` lists them, so
    the directory always describes one run. The input file (``result.source["path"]``)
    is never replaced or removed.

    Parameters
    ----------
    result : AnalysisResult
    out_dir : str or os.PathLike
        Created (with parents) if missing.
    plot : bool, default True
        Draw ``partition.png`` (and ``online.png``). Large graphs without grid
        coordinates are not drawn (a note says so).
    title : str, optional
        A prefix for the plot titles (e.g. the input's name).

    Returns
    -------
    list of str
        The names of the files written.

    Raises
    ------
    ogahc_nx.ParameterError
        If ``out_dir`` exists and is not a directory.
    PermissionError
        If ``out_dir`` may not be written to.
    IsADirectoryError
        If a directory is in the way of one of the output files (nothing is changed).
    ogahc_nx.atomic.InputOverwriteError
        If an output would replace or remove the input file (nothing is changed).
    ogahc_nx.atomic.OutputWriteError
        If the disk is full (the previous outputs are kept).

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.analysis import analyse_transitions, write_outputs
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> out = os.path.join(tempfile.mkdtemp(), "results")
    >>> write_outputs(analyse_transitions(moves, n_clusters=2), out, plot=False)
    ['partition.csv', 'bottlenecks.csv', 'betweenness.csv', 'summary.json']
    """
    out = Path(out_dir)
    reads = _input_paths([(getattr(result, "source", None) or {}).get("path")])
    check_output_dir(out, reads=reads)
    with staged_files(out, replaces=_previous_outputs, manifest="summary.json",
                      keep=reads) as stage:
        written = _write_all(result, stage, plot=plot, title=title)
    return written


def _previous_outputs(out):
    """The files of the run in ``out`` by its ``summary.json`` (none without one).

    Only these are removed when a run does not write them again: a file that merely has
    the name of an output (say, a log named ``online.csv``) is not an earlier run's.
    """
    try:
        with open(Path(out) / "summary.json", encoding="utf-8") as f:
            files = json.load(f).get("files")
    except (OSError, ValueError, AttributeError, RecursionError):
        return []
    if not isinstance(files, list):
        return []
    return [name for name in OUTPUT_FILES if name in files]


def _input_paths(paths):
    """The files and directories that ``paths`` (files, directories, globs) name."""
    out = []
    for path in paths:
        if path is None:
            continue
        path = os.fspath(path)
        if not os.path.exists(path) and any(c in path for c in "*?["):
            out.extend(glob.glob(path, recursive=True))
        else:
            out.append(path)
    return out


def check_output_dir(out_dir, *, reads=()):
    """Raise unless ``out_dir`` can be written to (or created); writes nothing.

    Called before an analysis starts, so that a bad ``--out`` fails at once.

    Parameters
    ----------
    out_dir : path-like
    reads : iterable of path-like
        The inputs of the command (files, Parquet directories, globs): an output of
        :data:`OUTPUT_FILES` may not be one of them.

    Raises
    ------
    ogahc_nx.ParameterError
        If ``out_dir`` (or the nearest existing directory above it) is not a directory.
    PermissionError
        If that directory may not be written to.
    ogahc_nx.atomic.InputOverwriteError
        If an output would replace or remove an input (e.g. ``analyse dl/online.csv
        --out dl``).

    Examples
    --------
    >>> import os, tempfile
    >>> from ogahc_nx.analysis import check_output_dir
    >>> check_output_dir(os.path.join(tempfile.mkdtemp(), "new", "results"))
    >>> path = os.path.join(tempfile.mkdtemp(), "file")
    >>> open(path, "w").close()
    >>> try:
    ...     check_output_dir(path)
    ... except ValueError as err:
    ...     print(str(err).endswith("exists and is not a directory"))
    True
    """
    out = Path(out_dir)
    existing = out.absolute()
    while not existing.exists() and existing != existing.parent:
        if existing.is_symlink():
            break
        existing = existing.parent
    if not existing.is_dir():
        what = "output directory" if existing == out.absolute() else "the path above the output directory"
        raise ParameterError(f"{what} {os.fspath(existing)!r} exists and is not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise PermissionError(13, "cannot write the outputs in this directory", os.fspath(existing))
    check_inputs_kept(out, OUTPUT_FILES, _input_paths(reads))


def _write_all(result, d, *, plot, title):
    from .. import __version__

    written = []
    timings = dict(result.timings)
    t = time.perf_counter()
    fields, values = _state_fields(result)
    label = {v: i for i, c in enumerate(result.partition) for v in c}
    with open(d / "partition.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields + ["cluster"])
        for v in canonical_order(result.graph):
            w.writerow(values(v) + [_cell(label.get(v))])
    written.append("partition.csv")

    with open(d / "bottlenecks.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["cluster_i", "cluster_j"] + fields + ["cluster"])
        for (i, j), states in result.bottlenecks.items():
            for v in canonical_order(states):
                w.writerow([i, j] + values(v) + [label[v]])
    written.append("bottlenecks.csv")

    rows = result.comparison.maxima
    extra = ["is_true", "distance_to_true"] if result.parameters.get("tolerance") is not None else []
    with open(d / "betweenness.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["rank"] + fields + ["score", "cluster", "is_boundary", "distance_to_boundary"] + extra)
        for r in rows:
            w.writerow([r["rank"]] + values(r["state"]) + [
                repr(float(r["score"])), _cell(r["cluster"]), r["is_boundary"],
                _cell(r["distance_to_boundary"]),
            ] + [_cell(r[c]) for c in extra])
    written.append("betweenness.csv")

    if result.history is not None:
        with open(d / "online.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["update", "n_transitions", "n_states", "n_clusters", "seconds"])
            for k, rec in enumerate(result.history, start=1):
                w.writerow([k, rec.n_transitions, sum(len(c) for c in rec.partition),
                            rec.n_clusters, f"{rec.seconds:.6f}"])
        written.append("online.csv")
    timings["tables"] = time.perf_counter() - t

    notes = list(result.notes)
    if plot:
        t = time.perf_counter()
        if result.stop is not None and result.history is None:
            plots.plot_profile(result, d / "profile.png", title)
            written.append("profile.png")
        skipped = plots.plot_skipped(result)
        if skipped:
            notes.append(skipped)
        else:
            plots.plot_partition(result, d / "partition.png", title)
            written.append("partition.png")
            plots.plot_clusters(result, d / "clusters.png", title)
            written.append("clusters.png")
            if result.history is not None:
                plots.plot_online(result, d / "online.png", title)
                written.append("online.png")
        timings["plot"] = time.perf_counter() - t

    summary = summary_dict(result)
    summary["timings"] = {k: round(v, 4) for k, v in timings.items()}
    summary["notes"] = notes
    summary["files"] = written + ["summary.json"]
    summary["ogahc_nx_version"] = __version__
    with open(d / "summary.json", "w") as f:
        json.dump(summary, f, indent=2, allow_nan=False)
        f.write("\n")
    written.append("summary.json")
    result.timings.update({k: timings[k] for k in ("tables", "plot") if k in timings})
    result.notes[:] = notes
    return written


def _state_fields(result):
    """CSV header and a row function for the states of ``result``."""
    states = list(result.graph)
    names = result.state_columns
    widths = {len(v) if isinstance(v, tuple) else None for v in states}
    if len(widths) == 1 and None not in widths:
        (width,) = widths
        if not names or len(names) != width:
            names = [f"state_{i}" for i in range(width)]
        fields, values = list(names), (lambda v: [_cell(x) for x in v])
    elif widths == {None}:
        fields = [names[0] if names and len(names) == 1 else "state"]
        values = lambda v: [_cell(v)]  # noqa: E731
    else:
        fields, values = ["state"], (lambda v: [repr(v) if isinstance(v, tuple) else _cell(v)])
    fields = _distinct_state_fields(fields)
    if result.cells is not None:
        cells = result.cells
        return fields + ["row", "col"], (lambda v: values(v) + list(cells.get(v, ("", ""))))
    return fields, values


#: The columns the tables write besides the state's (a state column may not take them).
_TABLE_COLUMNS = frozenset({"cluster", "cluster_i", "cluster_j", "rank", "score", "is_boundary",
                            "distance_to_boundary", "is_true", "distance_to_true", "row", "col"})


def _distinct_state_fields(fields):
    """State column names that are neither another table column nor repeated.

    A state column named ``cluster`` would give ``partition.csv`` the header
    ``cluster,cluster``: such a name gets the prefix ``state_`` (again, until it is free).

    Examples
    --------
    >>> from ogahc_nx.analysis.outputs import _distinct_state_fields
    >>> _distinct_state_fields(["x", "cluster", "rank", "x"])
    ['x', 'state_cluster', 'state_rank', 'state_x']
    """
    out, taken = [], set(_TABLE_COLUMNS)
    for name in fields:
        while name in taken:
            name = f"state_{name}"
        taken.add(name)
        out.append(name)
    return out


def _cell(x):
    if x is None:
        return ""
    if isinstance(x, float) and math.isinf(x):
        return ""
    return x
