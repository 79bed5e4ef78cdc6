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
