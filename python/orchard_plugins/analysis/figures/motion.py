"""Motion figures: duration, distance driven, stops and stopped time."""
from __future__ import annotations

import numpy as np

from ..metrics import cumulative_distance
from ..options import AnalysisOptions
from ..result import FigureSheet
from ..run import RunData
from ..trajectory import resample_pose

__all__ = ["distance_duration", "stop_figures", "stops_and_time"]


def distance_duration(run: RunData, opt: AnalysisOptions, out: FigureSheet):
    """duration_s, distance_m; returns the odometry distance profile (t, cumulative [m])."""
    spans = [s.t[[0, -1]] for s in (run.odom, run.cmd, run.pose) if s is not None and len(s)]
    if spans:
        out.fig["duration_s"] = float(max(s[1] for s in spans) - min(s[0] for s in spans))
    else:
        out.miss(["duration_s"], "no odometry, commands or pose messages")
    src = run.odom if run.odom is not None and len(run.odom) else run.pose
    if src is None or not len(src):
        out.miss(["distance_m", "oscillations_per_10m", "stops", "stopped_time_s"],
                 "no odometry or pose messages")
        return None
    tg, p, _ = resample_pose(src, opt.sample_rate, opt.gap)
    cum = cumulative_distance(p[:, :2])
    out.fig["distance_m"] = float(cum[-1])
    return tg, cum


def stop_figures(run: RunData, opt: AnalysisOptions, out: FigureSheet, odo) -> None:
    odom = run.odom
    if odom is not None and len(odom):
        out.series.update(odom_t=odom.t, odom_v=odom["v"], odom_w=odom["w"])
        out.fig["stops"], out.fig["stopped_time_s"] = stops_and_time(odom.t, np.abs(odom["v"]), opt)
    elif odo is not None and len(odo[0]) > 1:          # speed from the pose topic
        out.fig["stops"], out.fig["stopped_time_s"] = stops_and_time(
            odo[0], np.gradient(odo[1], odo[0]), opt)


def stops_and_time(t: np.ndarray, speed: np.ndarray, opt: AnalysisOptions):
    moving = speed >= max(opt.stop_speed, 1e-9)
    if not moving.any():
        return 0, 0.0
    first, last = np.flatnonzero(moving)[[0, -1]]
    m = moving[first:last + 1]
    tt = t[first:last + 1]
    edges = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(edges == -1) + 1      # first stopped sample
    ends = np.flatnonzero(edges == 1) + 1         # first moving sample after it
    dur = tt[ends] - tt[starts] if len(starts) else np.zeros(0)
    long_ = dur >= opt.stop_min_duration
    return int(np.count_nonzero(long_)), float(dur[long_].sum())
