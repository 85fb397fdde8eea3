"""The planner configuration: one shape for the simulator, the benchmark and the ROS nodes.

move_base fixes the shape: the plugins read their parameters under their own names
(config/improved_astar.yaml is loaded under ``~ImprovedAStarPlanner/``, config/improved_dwa.yaml
under ``~ImprovedDWAPlanner/``, the obstacle tracker's under ``~ImprovedDWAPlanner/tracker/``).
The simulator's ``planner_params``, a benchmark scenario's configuration and the standalone
navigation node take the same dictionary::

    {"ImprovedAStarPlanner": {"preset": ..., AStarParams fields, ROS adapter keys},
     "ImprovedDWAPlanner": {"preset": ..., DWAParams fields, ROS adapter keys,
                            "tracker": {ObstacleTrackerParams fields}}}

Every key is optional. The DWA's ``preset`` is also the tracker's (the paper's baseline keeps the
tracker it was measured with). The ROS adapter keys (topics, timeouts, publish switches,
``footprint_from_costmap``) mean nothing without ROS and are dropped, so the shipped YAML files
can be pasted as they are.

:func:`split_planner_params` is the one place that turns the dictionary into the planners'
arguments; :func:`from_legacy_shape` the one place that reads the simulator's former shape
``{"global": ..., "local": ..., "tracker": ...}``.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Dict, Optional

__all__ = ["ASTAR", "DWA", "TRACKER", "SECTIONS", "ASTAR_ADAPTER_KEYS", "DWA_ADAPTER_KEYS",
           "LEGACY_SECTIONS", "LegacyShapeWarning", "PlannerArgs", "planner_sections",
           "split_planner_params", "from_legacy_shape"]

#: Section of the improved A* (move_base: ~ImprovedAStarPlanner/).
ASTAR = "ImprovedAStarPlanner"
#: Section of the improved DWA (move_base: ~ImprovedDWAPlanner/).
DWA = "ImprovedDWAPlanner"
#: The obstacle tracker's section, inside DWA's (move_base: ~ImprovedDWAPlanner/tracker/).
TRACKER = "tracker"
SECTIONS = (ASTAR, DWA)

#: ROS-only keys of ~ImprovedDWAPlanner/ (adapter settings, not DWAParams fields).
DWA_ADAPTER_KEYS = ("odom_topic", "laser_topics", "map_topic", "scan_timeout",
                    "plan_retransform_distance", "plan_retransform_angle", "publish_markers",
                    "footprint_from_costmap")
#: ROS-only keys of ~ImprovedAStarPlanner/ (footprint_from_costmap: the move_base plugins read
#: costmap_2d's footprint; the simulator and the standalone node have their own costmaps, built
#: from their own parameters).
ASTAR_ADAPTER_KEYS = ("publish_clearance", "footprint_from_costmap")

#: The former top-level keys and where their contents go now.
LEGACY_SECTIONS = {"global": ASTAR, "local": DWA, "tracker": f"{DWA}.{TRACKER}"}


class LegacyShapeWarning(DeprecationWarning):
    """The former ``global`` / ``local`` / ``tracker`` shape was used (its own class, so the
    command line can show it: Python hides DeprecationWarnings outside ``__main__``)."""


@dataclass(frozen=True)
class PlannerArgs:
    """The planners' arguments: ``ImprovedAStar(astar_preset, **astar)``,
    ``ImprovedDWA(dwa_preset, **dwa)``, ``ObstacleTracker(dwa_preset, **tracker)``."""

    astar_preset: Optional[str]
    astar: Dict[str, Any]
    dwa_preset: Optional[str]
    dwa: Dict[str, Any]
    tracker: Dict[str, Any]


def _mapping(value, where: str) -> Dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise TypeError(f"{where} must be a mapping of parameters, got {value!r}")
    return dict(value)


def from_legacy_shape(params: Dict[str, Any], where: str = "planner_params",
                      stacklevel: int = 1) -> Dict[str, Any]:
    """``{"global": g, "local": l, "tracker": t}`` (the simulator's former shape) as
    ``{"ImprovedAStarPlanner": g, "ImprovedDWAPlanner": {**l, "tracker": t}}``, with a
    DeprecationWarning naming the new keys. ``where`` names the dictionary in the warning;
    ``stacklevel`` counts from the caller (1: the warning points at it)."""
    warnings.warn(f"{where}: the sections 'global', 'local' and 'tracker' are deprecated; use "
                  f"'{ASTAR}' (was 'global'), '{DWA}' (was 'local') and '{DWA}' -> '{TRACKER}' "
                  f"(was 'tracker'), the ROS parameter names of config/improved_astar.yaml and "
                  f"config/improved_dwa.yaml", LegacyShapeWarning, stacklevel=stacklevel + 1)
    dwa = _mapping(params.get("local"), f"{where}['local']")
    tracker = _mapping(params.get("tracker"), f"{where}['tracker']")
    if tracker:
        dwa[TRACKER] = tracker
    return {ASTAR: _mapping(params.get("global"), f"{where}['global']"), DWA: dwa}


def planner_sections(params: Optional[Dict[str, Any]], stacklevel: int = 1) -> Dict[str, Any]:
    """``params`` in the one shape (a copy; None is ``{}``): the former shape is converted by
    :func:`from_legacy_shape` (``stacklevel`` as there); another top-level key, or the two
    shapes mixed, is a TypeError."""
    params = _mapping(params, "planner_params")
    legacy = [k for k in params if k in LEGACY_SECTIONS]
    unknown = [k for k in params if k not in LEGACY_SECTIONS and k not in SECTIONS]
    if unknown:
        hint = (f" (a preset goes into a section: {{'{DWA}': {{'preset': ...}}}})"
                if "preset" in unknown else "")
        raise TypeError(f"planner_params: unknown section {unknown[0]!r} (expected {ASTAR!r} "
                        f"and {DWA!r}){hint}")
    if legacy:
        if len(legacy) < len(params):
            raise TypeError(f"planner_params mixes the former sections ({', '.join(legacy)}) "
                            f"with {ASTAR!r} / {DWA!r}: use only the latter")
        return from_legacy_shape(params, stacklevel=stacklevel + 1)
    return {k: _mapping(v, f"planner_params[{k!r}]") for k, v in params.items()}


def split_planner_params(params: Optional[Dict[str, Any]]) -> PlannerArgs:
    """The planners' arguments of a planner configuration (either shape, see
    :func:`planner_sections`); the ROS adapter keys are dropped, anything else unknown raises
    TypeError in the planners."""
    sections = planner_sections(params, stacklevel=2)
    a = {k: v for k, v in sections.get(ASTAR, {}).items() if k not in ASTAR_ADAPTER_KEYS}
    d = {k: v for k, v in sections.get(DWA, {}).items() if k not in DWA_ADAPTER_KEYS}
    tracker = _mapping(d.pop(TRACKER, None), f"planner_params[{DWA!r}][{TRACKER!r}]")
    return PlannerArgs(a.pop("preset", None), a, d.pop("preset", None), d, tracker)
