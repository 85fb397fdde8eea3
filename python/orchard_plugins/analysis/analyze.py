"""The paper's tracking figures from a recorded run (Xu et al., Figs. 8, 9, 11, 12).

:func:`analyze_bag` reads a ROS 1 / ROS 2 bag (bagio), :func:`analyze_run` computes the figures
from arrays (so the simulator can use it without a bag). Every figure that cannot be computed
soundly is ``None`` with its reason in ``AnalysisResult.missing``; every doubtful input is a line
in ``AnalysisResult.problems``. Definitions: docs/analysis.md and docs/benchmark_definition.md.

The entry of the analysis; the jobs are in their own modules: ``options`` (the flags),
``loading`` (topics, clock, cleaning), ``run`` (the loaded run), ``trajectory``, ``latency``,
``figures/`` (a module per figure family) and ``result``.
"""
from __future__ import annotations

import time
from typing import Optional

from .figures.clearance import CLEARANCE_KEYS, clearance_figures
from .figures.motion import distance_duration, stop_figures
from .figures.replans import replan_figures
from .figures.tracking import TRACK_KEYS, tracking_figures
from .figures.velocity import VELOCITY_KEYS, velocity_figures
from .latency import estimate_latency
from .loading import AMCL_POSE, PLAN_TOPIC_CANDIDATES, load_run
from .mapio import OccupancyMap, load_map
from .options import AnalysisOptions
from .result import FIGURE_KEYS, AnalysisResult, FigureSheet
from .run import Plan, RunData, Series
from .trajectory import trajectory

__all__ = ["AnalysisOptions", "AnalysisResult", "RunData", "Series", "Plan", "analyze_bag",
           "analyze_run", "load_run", "FIGURE_KEYS", "PLAN_TOPIC_CANDIDATES", "AMCL_POSE",
           "estimate_latency", "TRACK_KEYS", "VELOCITY_KEYS", "CLEARANCE_KEYS"]


def analyze_run(run: RunData, options: Optional[AnalysisOptions] = None,
                occupancy: Optional[OccupancyMap] = None) -> AnalysisResult:
    """Computes the figures of :data:`FIGURE_KEYS` from a :class:`RunData`."""
    opt = options or AnalysisOptions()
    opt.validate()
    out = FigureSheet(run.problems)
    odo = distance_duration(run, opt, out)
    wp, wpe = tracking_figures(run, opt, out, odo)
    replan_figures(run, opt, out)
    velocity_figures(run, opt, out)
    stop_figures(run, opt, out, odo)
    clearance_figures(run, opt, out, occupancy)
    traj = out.trajectory or trajectory(run)
    topics = dict(run.topics)
    if traj is not None and traj is run.fallback_pose:
        topics["pose"] = traj.name
    inputs = {"topics": topics, "time_base": run.time_base,
              "trajectory_frame": traj.frame if traj is not None else "",
              "plan_frames": sorted({p.frame for p in run.plans if len(p.poses)}),
              "sample_rate_hz": opt.sample_rate,
              "footprint_m": list(opt.footprint) if opt.footprint else None}
    return AnalysisResult(out.fig, out.missing, out.problems, inputs, out.series, wp, wpe,
                          [p for p in run.plans if len(p.poses)], occupancy)


def analyze_bag(path, options: Optional[AnalysisOptions] = None) -> AnalysisResult:
    """Reads ``path`` and computes the figures. Raises :class:`BagError` (unreadable bag) or
    :class:`MapError` (unusable --map); everything else is reported in the result."""
    opt = options or AnalysisOptions()
    opt.validate()
    t0 = time.perf_counter()
    occupancy = load_map(opt.map_path) if opt.map_path else None
    t1 = time.perf_counter()
    run = load_run(path, opt)
    t2 = time.perf_counter()
    result = analyze_run(run, opt, occupancy)
    t3 = time.perf_counter()
    result.inputs["timings_s"] = {"map": round(t1 - t0, 4), "read": round(t2 - t1, 4),
                                  "figures": round(t3 - t2, 4)}
    result.inputs["bag"] = str(path)
    result.run = run
    if opt.map_path:
        result.inputs["map"] = str(opt.map_path)
    return result
