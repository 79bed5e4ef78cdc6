"""Action lookup shared by the environments."""
from numbers import Integral

import numpy as np


def action_index(action, actions):
    """The index of ``action``: an index into ``actions`` or one of its elements (a move)."""
    n = len(actions)
    if isinstance(action, (Integral, np.integer)) and not isinstance(action, bool):
        if 0 <= action < n:
            return int(action)
    elif isinstance(action, tuple) and action in actions:
        return actions.index(action)
    raise ValueError(f"action must be an index in [0, {n}) or one of {actions}, got {action!r}")
