"""Writing an analysis: CSV tables, ``summary.json`` and plots, all or nothing."""
import csv
import json
import math
import os
import shutil
import tempfile
import time
from pathlib import Path

from ..errors import ParameterError
from ..partitions import canonical_order
from . import plots
from .summary import summary_dict

__all__ = ["write_outputs", "OUTPUT_FILES"]


#: Every file :func:`write_outputs` may write; nothing else in the directory is touched.
OUTPUT_FILES = (
    "partition.csv", "bottlenecks.csv", "betweenness.csv", "online.csv",
    "summary.json", "partition.png", "online.png",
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
    * ``partition.png`` and, online, ``online.png`` (unless ``plot=False``).

    The files are first written to a temporary directory next to ``out_dir`` and only
    moved into place once all of them are complete, so an error never leaves
    half-written outputs. An existing ``out_dir`` may hold other files: only the files
    above are replaced, and those of them this run does not write (e.g. ``online.csv``
    of an earlier online run, or the plots with ``plot=False``) are removed, so the
    directory always describes one run.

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
    if out.exists() and not out.is_dir():
        raise ParameterError(f"output directory {os.fspath(out)!r} exists and is not a directory")
    parent = out.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
    try:
        written = _write_all(result, tmp, plot=plot, title=title)
        if not out.exists():
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o777 & ~umask)
            try:
                os.rename(tmp, out)  # the whole directory at once
                return written
            except OSError:
                out.mkdir(parents=True, exist_ok=True)
        for name in written:
            os.replace(tmp / name, out / name)
        for name in OUTPUT_FILES:
            if name not in written and (out / name).is_file():
                (out / name).unlink()
        return written
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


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
        skipped = plots.plot_skipped(result)
        if skipped:
            notes.append(skipped)
        else:
            plots.plot_partition(result, d / "partition.png", title)
            written.append("partition.png")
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
    if result.cells is not None:
        cells = result.cells
        return fields + ["row", "col"], (lambda v: values(v) + list(cells.get(v, ("", ""))))
    return fields, values


def _cell(x):
    if x is None:
        return ""
    if isinstance(x, float) and math.isinf(x):
        return ""
    return x
