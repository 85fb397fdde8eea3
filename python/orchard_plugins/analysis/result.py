"""What the analysis returns: the figures (:data:`FIGURE_KEYS`), the reason of each missing one,
the doubtful inputs and the plot series; and the sheet the figure families fill in on the way."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from .mapio import OccupancyMap
from .run import Plan, RunData, Series

__all__ = ["FIGURE_KEYS", "AnalysisResult", "FigureSheet"]


#: Keys always present in ``AnalysisResult.figures`` (value None when missing).
FIGURE_KEYS = (
    "mean_tracking_error_m", "max_tracking_error_m", "p95_tracking_error_m",
    "distance_weighted_mean_tracking_error_m", "mean_waypoint_error_m", "max_waypoint_error_m",
    "linear_velocity_tracking_error_mps", "angular_velocity_tracking_error_radps",
    "linear_velocity_tracking_error_latency_compensated_mps",
    "angular_velocity_tracking_error_latency_compensated_radps",
    "command_latency_s", "command_latency_correlation",
    "oscillations", "oscillations_per_10m", "stops", "stopped_time_s",
    "replans", "goals", "plan_messages",
    "min_clearance_m", "min_clearance_centre_m",
    "distance_m", "duration_s", "tracking_samples",
)


@dataclass
class AnalysisResult:
    """Figures (``FIGURE_KEYS``, None where missing), the reason of each missing one, the
    doubtful inputs, the inputs used, and the series behind the plots."""

    figures: Dict[str, Optional[float]]
    missing: Dict[str, str]
    problems: List[str]
    inputs: Dict[str, object]
    series: Dict[str, np.ndarray] = field(default_factory=dict)
    waypoints: Optional[np.ndarray] = None          # (K, 2) key points in the plan frame
    waypoint_errors: Optional[np.ndarray] = None    # (K,) [m]
    plans: List[Plan] = field(default_factory=list)
    occupancy: Optional[OccupancyMap] = None
    run: Optional[RunData] = None                   # the loaded run (analyze_bag), for further reports

    def to_json(self) -> Dict[str, object]:
        out: Dict[str, object] = {k: _json_number(self.figures.get(k)) for k in FIGURE_KEYS}
        out["missing"] = dict(self.missing)
        out["problems"] = list(self.problems)
        out["inputs"] = self.inputs
        if self.waypoint_errors is not None:
            out["waypoints_m"] = [[round(float(a), 4), round(float(b), 4)]
                                  for a, b in self.waypoints]
            out["waypoint_errors_m"] = [round(float(e), 5) for e in self.waypoint_errors]
        return out


def _json_number(v):
    if v is None:
        return None
    if isinstance(v, (int, np.integer)):
        return int(v)
    v = float(v)
    return v if math.isfinite(v) else None


class FigureSheet:
    """What the figure families (``analysis.figures``) fill in: values, reasons of the missing
    ones, problems, plot series."""

    def __init__(self, problems: List[str]):
        self.fig: Dict[str, Optional[float]] = {k: None for k in FIGURE_KEYS}
        self.missing: Dict[str, str] = {}
        self.problems = list(problems)
        self.series: Dict[str, np.ndarray] = {}
        self.trajectory: Optional[Series] = None     # the one the tracking figures used

    def miss(self, keys, why: str) -> None:
        """Marks ``keys`` missing with ``why`` (the first reason given is kept)."""
        for k in keys:
            if self.fig.get(k) is None and k not in self.missing:
                self.missing[k] = why
