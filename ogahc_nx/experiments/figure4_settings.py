"""The settings of Figure 4: the parameter grids, how a setting is named, the paper's numbers.

Shared by the experiment (:mod:`ogahc_nx.experiments.figure4`, which re-exports every
name here) and its pictures (:mod:`ogahc_nx.experiments.figure4_plots`).
"""
__all__ = ["RHOS", "T_OS", "MS", "PARAMETER", "PAPER", "setting_label"]

#: The parameter grids of Figure 4.
RHOS = (0, 1, 2, 4, 6, 10, 15, 20, 30)
T_OS = (1, 2, 5, 10, 15, 20, 30)
MS = (5000, 10000, 20000, 30000, 40000, 50000)

#: Strategy -> name of its varied parameter (None for the baselines).
PARAMETER = {"none": None, "predefined": None, "ogahc": "rho", "lgp": "t_o", "offline": "m"}

#: What the paper reports about Figure 4 (Section 5): average reward per episode over
#: the first 1,000 episodes, mean ± SEM over 15 runs.
PAPER = {
    "predefined": {"mean": -296.3, "sem": 1.6},
    "none": {"mean": -395.5, "sem": 0.9},
    "lgp": "no more than -350 for any t_o",
    "offline": {"best_m": 30000, "mean": -306.8, "sem": 2.6},
    "ogahc": {"best_rho": 10, "mean": -294.5, "sem": 2.1, "all_rho_le_15": "> -305"},
    "first_skills": "OGAHC (rho = 10) finds skills close to the optimal ones within about the first 3 episodes",
    "ordering": "OGAHC ~ predefined > offline (best m) > LGP > none",
}


def setting_label(strategy, value):
    """The name of a setting in the summary and the figures, e.g. ``"ogahc rho=10"``.

    Examples
    --------
    >>> from ogahc_nx.experiments.figure4 import setting_label
    >>> setting_label("ogahc", 10), setting_label("none", None)
    ('ogahc rho=10', 'none')
    """
    name = PARAMETER[strategy]
    return strategy if name is None else f"{strategy} {name}={value}"
