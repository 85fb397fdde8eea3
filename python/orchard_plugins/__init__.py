"""orchard_plugins: improved A*-DWA fusion navigation for orchard weeding robots.

The algorithms live in the C++ core (``orchard_plugins._core``); the classes re-exported here are
thin Python front ends over it.
"""
from ._core import __version__

# Global planner (improved A*, eq. 5-7): Costmap, ImprovedAStar, PlanningError, ...
from .global_planner import *  # noqa: F401,F403
from .global_planner import __all__ as _global_all

# Local planner (improved DWA, eq. 8-10), obstacle tracker, fusion loop helpers.
from .local_planner import *  # noqa: F401,F403
from .local_planner import __all__ as _local_all

__all__ = ["__version__", *_global_all, *_local_all]
