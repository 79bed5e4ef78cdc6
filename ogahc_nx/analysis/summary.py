"""Summaries of an analysis: the JSON summary and the text ``ogahc-nx analyse`` prints."""
import math
import os

from ..persistence import jsonable

__all__ = ["console_text", "format_clusters", "summary_dict", "format_summary", "count"]


def summary_dict(result):
    """The JSON-ready summary of an :class:`AnalysisResult` (without timings of writing).

    Parameters
    ----------
    result : AnalysisResult

    Returns
    -------
    dict
        ``counts``, ``parameters``, ``comparison``, ``clusters``, ``timings``, the
        ``source`` and the package version (and ``ground_truth`` if there was one).

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions, summary_dict
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> summary = summary_dict(analyse_transitions(moves, n_clusters=2))
    >>> summary["counts"]["states"], summary["counts"]["clusters"]
    (7, 2)
    """
    from .. import __version__

    G = result.graph
    comp = {k: jsonable(v) for k, v in result.comparison.summary.items()}
    counts = {
        "states": G.number_of_nodes(),
        "transitions": result.n_transitions,
        "distinct_state_pairs": G.number_of_edges(),
        "actions": len(G.graph.get("actions", ())),
        "clusters": len(result.partition),
        "bottleneck_pairs": len(result.bottlenecks),
        "boundary_states": len(result.boundary_states),
        "betweenness_maxima": None if result.betweenness is None else len(result.betweenness),
    }
    if result.history is not None:
        counts["online_updates"] = len(result.history)
    out = {
        "ogahc_nx_version": __version__,
        "source": jsonable(result.source),
        "counts": counts,
        # JSON has no infinity: a parameter such as psi = -inf is kept as the text "-inf".
        "parameters": jsonable({k: str(v) if isinstance(v, float) and math.isinf(v) else v
                                for k, v in result.parameters.items()}),
        "comparison": comp,
        "clusters": [
            {"cluster": i, "size": len(c),
             "neighbours": sorted({j for p in result.bottlenecks for j in p if i in p} - {i})}
            for i, c in enumerate(result.partition)
        ],
    }
    stop = _stop_dict(result)
    if stop is not None:
        out["stop"] = stop
    if result.partition_baselines:
        out["partition_baselines"] = [row.to_dict() for row in result.partition_baselines]
    out["degenerate"] = None if result.degenerate is None else {
        "kind": result.degenerate, "suggestions": list(result.suggestions)}
    if result.preprocessing is not None:
        out["abstraction"] = jsonable(result.preprocessing)
    if result.terminal_states:
        counts["terminal_states"] = len(result.terminal_states)
    if result.ground_truth_accordance is not None:
        out["ground_truth"] = {
            "accordance": jsonable(result.ground_truth_accordance),
            "adjusted_rand_index": jsonable(result.ground_truth_ari),
            "n_true_doors": comp.get("n_true"),
            "tolerance": result.parameters.get("tolerance"),
            "precision_boundary": comp.get("precision_boundary"),
            "recall_boundary": comp.get("recall_boundary"),
            "precision_betweenness": comp.get("precision_betweenness"),
            "recall_betweenness": comp.get("recall_betweenness"),
        }
    out["timings"] = {k: round(v, 4) for k, v in result.timings.items()}
    return out


def _stop_dict(result):
    """How the clustering stopped: the rule asked for, and the door-ratio analysis."""
    p = result.parameters
    if p.get("online_every"):
        return {"rule": "psi", "psi": jsonable(p["psi"]), "n_clusters": len(result.partition)}
    if result.stop is None:
        return None
    choice = result.stop.to_dict()
    if p["psi"] == "auto":
        choice["method"] = choice.pop("rule")
        return {"rule": "auto", "psi": None, **choice, "n_clusters": len(result.partition)}
    rule = "n_clusters" if p["n_clusters"] is not None else "psi"
    return {"rule": rule, "psi": jsonable(p["psi"]), "n_clusters": len(result.partition),
            "auto": choice}


def _stop_line(result):
    p = result.parameters
    if result.stop is None or p.get("online_every"):
        return None
    if p["psi"] == "auto":
        return result.stop.describe()
    what = f"n_clusters {p['n_clusters']}" if p["n_clusters"] is not None else f"psi {p['psi']:g}"
    k = result.stop.n_clusters
    return (f"{what} (fixed); the automatic stop (--psi auto) would give "
            f"{count(k, 'cluster')}")


def format_summary(result, *, out_dir=None, files=None):
    """The short, readable summary that ``ogahc-nx analyse`` prints.

    Parameters
    ----------
    result : AnalysisResult
    out_dir : str or os.PathLike, optional
        With ``files``: the directory the files were written to (a last line says so).
    files : list of str, optional
        The names of the files written.

    Returns
    -------
    str

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions, format_summary
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> print(format_summary(analyse_transitions(moves, n_clusters=2)))  # doctest: +ELLIPSIS
    states       7 (12 transitions, 12 distinct state pairs, 2 actions)
    clusters     2 (ncut linkage, off_policy weights, n_clusters 2, offline)
    stop         n_clusters 2 (fixed); the automatic stop (--psi auto) would give 1 cluster
    bottlenecks  2 boundary states between 1 connected cluster pair
    betweenness  1 local maximum (exact): 1 on a boundary, Jaccard 0.50, mean distance 0.0 hops
    time         ... s (cluster ..., betweenness ...)
    """
    p = result.parameters
    G = result.graph
    lines = []
    lines.append(
        f"states       {G.number_of_nodes():,} ({result.n_transitions:,} transitions, "
        f"{G.number_of_edges():,} distinct state pairs, "
        f"{count(len(G.graph.get('actions', ())), 'action')})"
    )
    pre = result.preprocessing
    if pre is not None:
        lines.append(f"abstraction  {_describe_preprocessing(pre)}")
    if result.terminal_states:
        how = {"attach": "left out of the clustering, attached to the cluster they are "
                         "entered from most", "separate": "left out, one cluster each",
               "cluster": "clustered as usual"}[p.get("terminal", "cluster")]
        lines.append(f"terminal     {count(len(result.terminal_states), 'terminal state')} ({how})")
    stop = (f"n_clusters {p['n_clusters']}" if p["n_clusters"] is not None
            else "psi auto" if p["psi"] == "auto" else f"psi {p['psi']:g}")
    if p.get("refine"):
        stop += ", refined"
    mode = (f"online, re-clustered every {p['online_every']:,} transitions "
            f"({count(len(result.history), 'update')})" if p["online_every"] else "offline")
    smooth_txt = f", rho {p['rho']:g}" if p["rho"] or p["online_every"] else ""
    lines.append(f"clusters     {len(result.partition):,} ({p['criterion']} linkage, {p['weights']} weights, "
                 f"{stop}{smooth_txt}, {mode})")
    stop_line = _stop_line(result)
    if stop_line:
        lines.append(f"stop         {stop_line}")
    if result.degenerate:
        more = ("; " + "; ".join(result.suggestions) if result.suggestions else "")
        lines.append(f"degenerate   {result.degenerate}{more}")
    n_pairs = len(result.bottlenecks)
    lines.append(f"bottlenecks  {count(len(result.boundary_states), 'boundary state')} between "
                 f"{count(n_pairs, 'connected cluster pair')}")
    s = result.comparison.summary
    if result.betweenness is None:
        lines.append("betweenness  skipped")
    else:
        mean = s["mean_distance"]
        mean_txt = "" if math.isnan(mean) else f", mean distance {mean:.1f} hops"
        jac = "" if math.isnan(s["jaccard"]) else f", Jaccard {s['jaccard']:.2f}"
        lines.append(
            f"betweenness  {count(s['n_maxima'], 'local maximum', 'local maxima')} ({p['betweenness']}): "
            f"{s['n_overlap']} on a boundary{jac}{mean_txt}"
        )
    if result.partition_baselines:
        from ..partition_baselines import format_comparison

        for row in result.partition_baselines:
            lines.append(f"compare      {format_comparison(row)}")
    if result.ground_truth_accordance is not None:
        tol = p["tolerance"]
        ari = "" if result.ground_truth_ari is None else f", ARI {result.ground_truth_ari:.3f}"
        lines.append(f"truth        accordance {result.ground_truth_accordance:.3f}{ari} with the "
                     "true partition")
        lines.append(f"doors        {count(s['n_true'], 'true door state')} (matched within "
                     f"{count(tol, 'hop')}): boundaries precision "
                     f"{_ratio(s['precision_boundary'])}, recall {_ratio(s['recall_boundary'])}")
        lines.append(f"             betweenness maxima precision {_ratio(s['precision_betweenness'])}, "
                     f"recall {_ratio(s['recall_betweenness'])}")
    t = result.timings
    total = sum(t.get(k, 0) for k in ("analysis", "read", "record", "tables", "plot"))
    parts = [f"{k} {t[k]:.2f}" for k in ("read", "record", "cluster", "betweenness", "plot")
             if k in t]
    lines.append(f"time         {total:.2f} s ({', '.join(parts)})")
    for note in result.notes:
        lines.append(f"note         {note}")
    if out_dir is not None and files:
        lines.append(f"wrote        {os.path.join(os.fspath(out_dir), '')}: {', '.join(files)}")
    return "\n".join(lines)


def _describe_preprocessing(pre):
    a = pre.get("state") or {}
    kind = a.get("kind")
    if kind == "grid":
        text = f"grid cells of {_numbers(a['cell_size'])} (origin {_numbers(a['origin'])})"
    elif kind == "kmeans":
        text = f"nearest of {a['n_states']} k-means centres (seed {a['seed']})"
    elif kind:
        text = str(a.get("name", kind))
    else:
        text = "none"
    parts = [text]
    for key, name in (("state_key", "key"), ("dims", "components"), ("state_attr", "attribute")):
        if pre.get(key) is not None:
            parts.append(f"{name} {pre[key]}")
    if pre.get("one_hot"):
        parts.append("one-hot index")
    if pre.get("state_fn") is not None:
        parts.append(f"state function {pre['state_fn']}")
    if pre.get("actions") not in (None, "auto"):
        parts.append(f"actions {pre['actions']}")
    if pre.get("self_loops") is not None:
        dropped = pre.get("self_loops_dropped")
        parts.append(f"self-loops {pre['self_loops']}"
                     + (f" ({dropped:,} dropped)" if dropped else ""))
    return "; ".join(parts)


def _numbers(values):
    values = list(values) if isinstance(values, (list, tuple)) else [values]
    return values[0] if len(values) == 1 else "x".join(f"{v:g}" for v in values)


#: The listing shows this many clusters; partition.csv has every state.
LISTED_CLUSTERS = 30


def state_warning(result, *, max_components=16, distinct=0.9):
    """A warning when the states look like raw observations rather than states, or None.

    States with more than ``max_components`` components, or a log where nearly every
    transition (``distinct``) has a state not seen before, are rarely what the clustering
    should see: pick components, make cells or centres, or decode the observation.

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> from ogahc_nx.analysis.summary import state_warning
    >>> moves = [(tuple([s] * 20), 0, tuple([s + 1] * 20)) for s in range(5)]
    >>> print(state_warning(analyse_transitions(moves, n_clusters=1, betweenness_k=0)))
    ... # doctest: +NORMALIZE_WHITESPACE
    warning: the states have 20 components; are they raw observations? --state-dims I J ...
    picks components, --cell-size H or --kmeans N makes cells or centres, --one-hot
    decodes one-hot vectors, --state-fn MODULE:FUNC any observation
    """
    G = result.graph
    widths = {len(v) for v in G if isinstance(v, tuple)}
    n = G.number_of_nodes()
    if widths and max(widths) > max_components:
        why = f"the states have {max(widths)} components"
    elif n >= 100 and n >= distinct * result.n_transitions:
        why = (f"{n:,} states for {result.n_transitions:,} transitions: nearly every observation "
               "is new")
    else:
        return None
    return (f"warning: {why}; are they raw observations? --state-dims I J ... picks "
            "components, --cell-size H or --kmeans N makes cells or centres, --one-hot "
            "decodes one-hot vectors, --state-fn MODULE:FUNC any observation")


def format_clusters(result, *, max_states=6, max_clusters=LISTED_CLUSTERS):
    """One line per cluster: size, extent (numeric tuple states) or first states, neighbours.

    At most ``max_clusters`` lines (a last line says how many more), states cut to 40
    characters and at most 12 neighbours each, so the listing stays short for any input.

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> from ogahc_nx.analysis.summary import format_clusters
    >>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
    >>> print(format_clusters(analyse_transitions(moves, n_clusters=2, betweenness_k=0)))
    clusters:
      0:  4 states: 0, 1, 2, 3; borders 1
      1:  3 states: 4, 5, 6; borders 0
    """
    from numbers import Real

    from ..partitions import canonical_order

    lines = ["clusters:"]
    width = len(str(max((len(c) for c in result.partition), default=0)))
    terminal = result.terminal_states
    neighbours = {}
    for p in result.bottlenecks:
        for j in p:
            neighbours.setdefault(j, set()).update(p)
    for i, c in enumerate(result.partition):
        if i == max_clusters:
            lines.append(f"  ... {len(result.partition) - i:,} more clusters "
                         "(partition.csv lists every state)")
            break
        states = canonical_order(c)
        nbrs = sorted(neighbours.get(i, set()) - {i})
        dims = {len(v) if isinstance(v, tuple) else None for v in states}
        if len(dims) == 1 and None not in dims and len(states) > max_states and all(
                isinstance(x, Real) for v in states for x in v):
            (d,) = dims
            where = ", ".join(f"{min(v[k] for v in states)}..{max(v[k] for v in states)}"
                              for k in range(d))
            what = f"components {where}"
        else:
            shown = ", ".join(_cut(str(v)) for v in states[:max_states])
            what = shown + (", ..." if len(states) > max_states else "")
        n_term = sum(1 for v in c if v in terminal)
        term = f" ({n_term} terminal)" if n_term else ""
        borders = ", ".join(map(str, nbrs[:12])) + (", ..." if len(nbrs) > 12 else "")
        lines.append(f"  {i}: {len(c):{width}d} states{term}: {what}; "
                     f"borders {borders or 'none'}")
    return "\n".join(lines)


def _cut(text, limit=40):
    return text if len(text) <= limit else text[:limit - 3] + "..."


def console_text(text):
    r"""``text`` for a terminal: control characters escaped, line breaks kept.

    States and file names are data: an ANSI escape sequence, a carriage return or a
    right-to-left override inside a state string would act on the terminal instead of
    being shown. Every character that is not printable (``str.isprintable``) is written
    as its Python escape (``\x1b``, ``\r``, ``\u202e``).

    Examples
    --------
    >>> from ogahc_nx.analysis.summary import console_text
    >>> print(console_text("0: 2 states: red\x1b[31m, a\rb\nnext line"))
    0: 2 states: red\x1b[31m, a\rb
    next line
    """
    return "\n".join(line if line.isprintable() else "".join(
        c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in line)
        for line in text.split("\n"))


def count(n, one, many=None):
    """``n`` with the singular noun ``one`` or the plural ``many`` (default ``one + "s"``).

    Examples
    --------
    >>> from ogahc_nx.analysis.summary import count
    >>> count(1, "cluster"), count(1200, "cluster"), count(2, "maximum", "maxima")
    ('1 cluster', '1,200 clusters', '2 maxima')
    """
    return f"{n:,} {one if n == 1 else (many or one + 's')}"


def _ratio(x):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"
