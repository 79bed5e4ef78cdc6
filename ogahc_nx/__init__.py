"""ogahc_nx — skills and bottlenecks in RL state-transition graphs (OGAHC) on NetworkX."""
__version__ = "0.1.0"

from .transition_graph import *  # noqa: F401,F403
from .weights import *  # noqa: F401,F403
from .linkage import *  # noqa: F401,F403
from .partitions import *  # noqa: F401,F403
from .bottlenecks import *  # noqa: F401,F403
from .skills import *  # noqa: F401,F403
from .constraints import *  # noqa: F401,F403
from .agglomerative import *  # noqa: F401,F403
from .accordance import *  # noqa: F401,F403
from .smoothing import *  # noqa: F401,F403
from .online import *  # noqa: F401,F403
from .persistence import StateFileError  # noqa: F401
from .lgp import *  # noqa: F401,F403
from .baselines import *  # noqa: F401,F403
from . import agents, analysis, draw, envs  # noqa: F401
from .generators import *  # noqa: F401,F403
from .io import *  # noqa: F401,F403

_LAZY = {
    # Gymnasium is an optional extra: these load it on first access.
    "TransitionRecorder": "ogahc_nx.recorder",
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'ogahc_nx' has no attribute {name!r}")
