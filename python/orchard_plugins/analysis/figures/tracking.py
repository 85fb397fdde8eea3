"""Tracking figures: the distance of the trajectory to the global plan in force (mean, max,
95th percentile, distance-weighted mean) and the errors at the key points (Xu et al., Figs. 9,
11, 12)."""
from __future__ import annotations

from typing import Tuple

import numpy as np

from ..metrics import cumulative_distance, lateral_errors, project_to_path
from ..options import AnalysisOptions
from ..result import FigureSheet
from ..run import Plan, RunData
from ..trajectory import resample_pose, trajectory, trajectory_in

__all__ = ["TRACK_KEYS", "tracking_figures", "key_points"]


TRACK_KEYS = ("mean_tracking_error_m", "max_tracking_error_m", "p95_tracking_error_m",
              "distance_weighted_mean_tracking_error_m", "tracking_samples",
              "mean_waypoint_error_m", "max_waypoint_error_m")


def key_points(ref: Plan, opt: AnalysisOptions) -> np.ndarray:
    """--waypoints, or n_waypoints evenly spaced by arc length along ``ref`` (ends included)."""
    if opt.waypoints is not None:
        return np.asarray(opt.waypoints, dtype=np.float64)
    arc = cumulative_distance(ref.poses[:, :2])
    s = np.linspace(0.0, arc[-1], int(opt.n_waypoints))
    return np.column_stack([np.interp(s, arc, ref.poses[:, 0]), np.interp(s, arc, ref.poses[:, 1])])


def tracking_figures(run: RunData, opt: AnalysisOptions, out: FigureSheet, odo) -> Tuple:
    """Tracking error to the plan in force and key-point errors; returns (key points, their
    errors) or (None, None)."""
    traj = trajectory(run)
    plans = run.plans
    plan_frames = sorted({p.frame for p in plans if len(p.poses)})
    if traj is None or len(traj) < 2:
        why = run.missing_inputs.get("pose") or run.missing_inputs.get("odometry") or \
            "fewer than 2 trajectory poses"
        out.miss(TRACK_KEYS, f"no trajectory: {why}")
        return None, None
    if not plans:
        out.miss(TRACK_KEYS, f"no global plan: {run.missing_inputs.get('plan', 'no plan messages')}")
        return None, None
    if not plan_frames:
        out.miss(TRACK_KEYS, "every global plan in the bag is empty")
        return None, None
    if len(plan_frames) > 1:
        out.problems.append(f"plan: plans in several frames ({', '.join(plan_frames)}): "
                            f"using '{plan_frames[0]}' ones")
    pframe = plan_frames[0]
    tg, pose, valid = resample_pose(traj, opt.sample_rate, opt.gap)
    gaps = int(np.count_nonzero(~valid))
    if gaps:
        out.problems.append(f"trajectory: {gaps} sample(s) inside gaps > {opt.gap} s of "
                            f"{traj.name} skipped")
    in_plan, ok, why = trajectory_in(pframe, run, tg, pose, traj.frame)
    alt = run.fallback_pose
    if in_plan is None and alt is not None and len(alt) >= 2 and alt.frame == pframe:
        out.problems.append(f"tracking: {why}; using {alt.name} (frame '{alt.frame}') as the "
                            f"trajectory instead")
        traj = alt
        tg, pose, valid = resample_pose(traj, opt.sample_rate, opt.gap)
        in_plan, ok, why = pose, np.ones(len(tg), bool), None
    if in_plan is None:
        out.miss(TRACK_KEYS, why)
        out.problems.append(f"tracking: {why}")
        return None, None
    valid &= ok
    out.trajectory = traj
    usable = [p for p in plans if p.frame == pframe]
    which = np.searchsorted(np.array([p.t for p in usable]), tg, side="right") - 1
    err = np.full(tg.size, np.nan)
    signed = np.full(tg.size, np.nan)
    for j in np.unique(which[(which >= 0) & valid]):
        if len(usable[j].poses) == 0:        # an empty plan: nothing in force
            continue
        sel = (which == j) & valid
        d, sd, _ = project_to_path(in_plan[sel, :2], usable[j].poses[:, :2])
        err[sel], signed[sel] = d, sd
    good = np.isfinite(err)
    before = int(np.count_nonzero(valid & (which < 0)))
    if before:
        out.problems.append(f"tracking: {before} sample(s) before the first plan skipped")
    if not good.any():
        out.miss(TRACK_KEYS, "no trajectory sample has a plan in force")
    else:
        e = err[good]
        f = out.fig
        f["mean_tracking_error_m"] = float(e.mean())
        f["max_tracking_error_m"] = float(e.max())
        f["p95_tracking_error_m"] = float(np.percentile(e, 95))
        f["tracking_samples"] = int(e.size)
        along = np.interp(tg, *odo) if odo is not None else cumulative_distance(in_plan[:, :2])
        w = np.gradient(along)[good]
        if w.sum() > 0:
            f["distance_weighted_mean_tracking_error_m"] = float((e * w).sum() / w.sum())
        else:
            out.miss(["distance_weighted_mean_tracking_error_m"], "the robot did not move")
        out.series.update(track_t=tg[good], track_err=e, track_signed=signed[good],
                          track_dist=along[good])
    out.series.update(traj_t=tg[valid], traj_xy=in_plan[valid, :2])
    driven = in_plan[valid, :2]
    if len(driven) == 0:
        out.miss(["mean_waypoint_error_m", "max_waypoint_error_m"], "no valid trajectory")
        return None, None
    wp = key_points(next(p for p in usable if len(p.poses)), opt)
    wpe = lateral_errors(wp, driven)
    out.fig["mean_waypoint_error_m"] = float(wpe.mean())
    out.fig["max_waypoint_error_m"] = float(wpe.max())
    return wp, wpe
