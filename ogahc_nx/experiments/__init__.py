r"""The paper's experiments, reproducible from the command line: ``ogahc-nx experiment NAME``.

* ``linkage`` — Figure 1 (Section 4.1): linkage criteria under biased exploration and
  stochastic transitions (:mod:`ogahc_nx.experiments.figure1`);
* ``online`` — Figure 2 (Section 4.2): OGAHC against offline clustering over time
  (:mod:`ogahc_nx.experiments.figure2`);
* ``multitask`` — Figure 4 (Section 5): the hierarchical agent in the multi-task maze
  (:mod:`ogahc_nx.experiments.figure4`);
* ``skill-kinds`` — next to Figure 4: the same agent with door skills, terminal-state
  skills or both, predefined and from LGP (:mod:`ogahc_nx.experiments.skill_kinds`).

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
from .runner import *  # noqa: F401,F403  (the runner's public names)

__all__ = ["EXPERIMENTS", "available_experiments", "get_experiment", "register_experiment"]
__all__ += runner.__all__

#: Experiment name -> module path.
EXPERIMENTS = {
    "linkage": "ogahc_nx.experiments.figure1",
    "online": "ogahc_nx.experiments.figure2",
    "multitask": "ogahc_nx.experiments.figure4",
    "skill-kinds": "ogahc_nx.experiments.skill_kinds",
}

_REQUIRED = ("add_arguments", "run")


def register_experiment(name, module):
    """Register (or replace) an experiment: ``module`` is a module path or a module object.

    Parameters
    ----------
    name : str
        The experiment's name (``ogahc-nx experiment NAME``).
    module : str or module
        A module path, imported when the experiment is first asked for (by
        :func:`get_experiment` or :func:`available_experiments`), or a module object
        (any object with callable ``add_arguments`` and ``run``), checked now.

    Returns
    -------
    None

    Raises
    ------
    ValueError
        If ``name`` is not a non-empty string.
    TypeError
        If the module object lacks ``add_arguments`` or ``run``.

    Examples
    --------
    >>> import types
    >>> from ogahc_nx.experiments import EXPERIMENTS, get_experiment, register_experiment
    >>> toy = types.ModuleType("toy")
    >>> toy.DESCRIPTION = "a toy experiment"
    >>> toy.add_arguments = lambda parser: parser
    >>> toy.run = lambda args: {"outputs": []}
    >>> register_experiment("toy", toy)
    >>> get_experiment("toy").run(None)
    {'outputs': []}
    >>> del EXPERIMENTS["toy"]  # leave the registry as it was
    >>> register_experiment("broken", types.ModuleType("broken"))
    Traceback (most recent call last):
    ...
    TypeError: experiment 'broken': module 'broken' lacks ['add_arguments', 'run']
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"experiment name must be a non-empty string, got {name!r}")
    if not isinstance(module, str):
        _check_module(name, module)
    EXPERIMENTS[name] = module


def get_experiment(name):
    """The module of experiment ``name``.

    Parameters
    ----------
    name : str
        A registered experiment name, e.g. ``"linkage"``, ``"online"``, ``"multitask"``.

    Returns
    -------
    module
        The experiment's module (imported now if it was registered by path), with
        ``DESCRIPTION``, ``add_arguments`` and ``run``.

    Raises
    ------
    ValueError
        If no such experiment is registered.
    ImportError
        If the registered module path cannot be imported.
    TypeError
        If the module lacks ``add_arguments`` or ``run``.

    Examples
    --------
    >>> from ogahc_nx.experiments import get_experiment
    >>> get_experiment("linkage").__name__
    'ogahc_nx.experiments.figure1'
    >>> get_experiment("online").DESCRIPTION
    'Figure 2: OGAHC (every 500 steps, several rho) vs offline clustering after m steps'
    >>> get_experiment("figure3")
    Traceback (most recent call last):
    ...
    ValueError: unknown experiment 'figure3'; expected one of ['linkage', 'multitask', 'online'...]
    """
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}; expected one of {sorted(EXPERIMENTS)}")
    return _load(name, EXPERIMENTS[name])


def available_experiments():
    """``{name: module}`` of the registered experiments, in registry order.

    Returns
    -------
    dict
        ``{name: module}``; modules registered by path are imported now.

    Raises
    ------
    ImportError
        If a registered module path cannot be imported (never silently skipped).
    TypeError
        If a registered module lacks ``add_arguments`` or ``run``.

    Examples
    --------
    >>> from ogahc_nx.experiments import available_experiments
    >>> experiments = available_experiments()
    >>> list(experiments)
    ['linkage', 'online', 'multitask'...]
    >>> experiments["multitask"].DESCRIPTION
    'Figure 4: reward per episode of OGAHC, LGP, offline clustering, predefined and no skills'
    """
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
