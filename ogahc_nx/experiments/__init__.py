r"""The paper's experiments, reproducible from the command line: ``ogahc-nx experiment NAME``.

* ``linkage`` — Figure 1 (Section 4.1): linkage criteria under biased exploration and
  stochastic transitions (:mod:`ogahc_nx.experiments.figure1`);
* ``online`` — Figure 2 (Section 4.2): OGAHC against offline clustering over time
  (:mod:`ogahc_nx.experiments.figure2`);
* ``multitask`` — Figure 4 (Section 5): the hierarchical agent in the multi-task maze
  (:mod:`ogahc_nx.experiments.figure4`).

Every experiment is a module with

* ``DESCRIPTION`` — one line for ``--help``;
* ``add_arguments(parser)`` — its options (most use
  :func:`~ogahc_nx.experiments.runner.add_runner_arguments`);
* ``run(args) -> dict`` — run it from parsed arguments, write the outputs into
  ``args.out`` and return the summary (with ``"outputs"``: the files written).

:data:`EXPERIMENTS` maps names to module paths; an experiment is added by adding its module
and one line here (or a call to :func:`register_experiment`). A registered module that
cannot be imported is an error, never silently skipped. The generic machinery — executors, seeds,
atomic outputs — is :mod:`ogahc_nx.experiments.runner`.
"""
import importlib

from . import runner
from .runner import (  # noqa: F401
    SINGLE_THREAD_ENV,
    add_runner_arguments,
    derive_seed,
    make_executor,
    mean_sem,
    run_tasks,
    ttest_pvalue,
    save_figure,
    task_seeds,
    task_store,
    write_csv,
    write_summary,
)

__all__ = ["EXPERIMENTS", "available_experiments", "get_experiment", "register_experiment"]
__all__ += runner.__all__

#: Experiment name -> module path.
EXPERIMENTS = {
    "linkage": "ogahc_nx.experiments.figure1",
    "online": "ogahc_nx.experiments.figure2",
    "multitask": "ogahc_nx.experiments.figure4",
}

_REQUIRED = ("add_arguments", "run")


def register_experiment(name, module):
    """Register (or replace) an experiment: ``module`` is a module path or a module object."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"experiment name must be a non-empty string, got {name!r}")
    if not isinstance(module, str):
        _check_module(name, module)
    EXPERIMENTS[name] = module


def get_experiment(name):
    """The module of experiment ``name``.

    Raises
    ------
    ValueError
        If no such experiment is registered.
    """
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}; expected one of {sorted(EXPERIMENTS)}")
    return _load(name, EXPERIMENTS[name])


def available_experiments():
    """``{name: module}`` of the registered experiments, in registry order."""
    return {name: _load(name, module) for name, module in EXPERIMENTS.items()}


def _load(name, module):
    if not isinstance(module, str):
        return module
    mod = importlib.import_module(module)
    _check_module(name, mod)
    return mod


def _check_module(name, mod):
    missing = [attr for attr in _REQUIRED if not callable(getattr(mod, attr, None))]
    if missing:
        raise TypeError(f"experiment {name!r}: module {getattr(mod, '__name__', mod)!r} lacks {missing}")
