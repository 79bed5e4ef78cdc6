r"""One-call analysis of a transition log: clusters, bottlenecks and the betweenness baseline.

:func:`analyse_transitions` is what ``ogahc-nx analyse`` runs, usable from a notebook as
well; :func:`write_outputs` writes its result as CSV, JSON and PNG files, atomically;
:func:`format_summary` gives the short text the command prints. Inputs come from
:func:`read_log` (a file, via :func:`ogahc_nx.io.read_transitions`) or
:func:`record_environment` (a random-policy run of a Gymnasium environment). The package
ships an example log (:func:`demo_log_path`), which ``ogahc-nx demo`` analyses.

Modules
-------
pipeline
    :func:`analyse_transitions`, its parameters checked once (:func:`check_parameters`),
    and :class:`AnalysisResult`.
logs
    :func:`read_log`: a transition file for the pipeline.
recording
    :func:`record_environment`: a random-policy run of a Gymnasium environment.
outputs
    :func:`write_outputs`: the CSV tables and ``summary.json``, all or nothing.
plots
    ``partition.png`` and ``online.png``.
summary
    :func:`summary_dict` (JSON) and :func:`format_summary` (text).
demo
    The example log and its ground truth.
frozenlake_log
    A Q-learning agent's FrozenLake log (:func:`frozenlake_log_path`,
    :func:`read_frozenlake_log`), the data of notebook 10.
progress
    Progress bars on stderr.

Examples
--------
>>> from ogahc_nx.analysis import analyse_transitions, format_summary
>>> moves = [(s, d, s + d) for s in range(7) for d in (-1, 1) if 0 <= s + d < 7]
>>> result = analyse_transitions(moves, n_clusters=2)
>>> result.partition
[frozenset({0, 1, 2, 3}), frozenset({4, 5, 6})]
"""
from .demo import (
    DEMO_ACTION_NAMES,
    DEMO_COLUMNS,
    DEMO_LOG,
    DEMO_MDP,
    DEMO_TRAJECTORY,
    demo_ground_truth,
    demo_log_path,
    write_demo_log,
)
from .frozenlake_log import (
    FROZENLAKE_COLUMNS,
    frozenlake_log_path,
    read_frozenlake_log,
)
from .logs import PROGRESS_BYTES, read_log
from .outputs import OUTPUT_FILES, check_output_dir, write_outputs
from .pipeline import (
    DEFAULT_OFFLINE_PSI,
    EXACT_BETWEENNESS_LIMIT,
    SAMPLED_BETWEENNESS_K,
    AnalysisResult,
    analyse_transitions,
    check_parameters,
    run_analysis,
)
from .plots import PLOT_LIMIT_GRID, PLOT_LIMIT_LAYOUT
from .recording import record_environment
from .summary import format_summary, summary_dict

__all__ = [
    "AnalysisResult",
    "analyse_transitions",
    "check_parameters",
    "run_analysis",
    "read_log",
    "record_environment",
    "write_outputs",
    "check_output_dir",
    "format_summary",
    "summary_dict",
    "demo_log_path",
    "demo_ground_truth",
    "write_demo_log",
    "DEMO_MDP",
    "DEMO_TRAJECTORY",
    "DEMO_COLUMNS",
    "OUTPUT_FILES",
    "DEFAULT_OFFLINE_PSI",
    "EXACT_BETWEENNESS_LIMIT",
    "SAMPLED_BETWEENNESS_K",
    "DEMO_LOG",
    "DEMO_ACTION_NAMES",
    "frozenlake_log_path",
    "read_frozenlake_log",
    "FROZENLAKE_COLUMNS",
    "PROGRESS_BYTES",
    "PLOT_LIMIT_LAYOUT",
    "PLOT_LIMIT_GRID",
]
