"""Hierarchical RL agents and skill discovery strategies (Section 5).

* :class:`HierarchicalAgent`: the two-level agent learning by intra-option Q-learning;
* :class:`SkillOption`: a skill (skill prototype over integer states plus its values);
* :func:`make_discovery` and the strategies ``none``, ``predefined``, ``ogahc``,
  ``offline`` and ``lgp`` behind the :class:`SkillDiscovery` interface;
* :func:`run_multitask`: one seeded run of the multi-task maze experiment.
"""
from . import discovery, hierarchical, multitask, options
from .options import *  # noqa: F401,F403
from .hierarchical import *  # noqa: F401,F403
from .discovery import *  # noqa: F401,F403
from .multitask import *  # noqa: F401,F403

__all__ = options.__all__ + hierarchical.__all__ + discovery.__all__ + multitask.__all__
