"""Clearance figures: the smallest distance of the trajectory's centre and of its footprint to an
obstacle of the map (--map)."""
from __future__ import annotations

from typing import Optional

import numpy as np

from ...se2 import apply
from ..mapio import OccupancyMap, footprint_outline
from ..options import AnalysisOptions
from ..result import FigureSheet
from ..run import RunData
from ..trajectory import resample_pose, trajectory, trajectory_in

__all__ = ["CLEARANCE_KEYS", "clearance_figures"]


CLEARANCE_KEYS = ("min_clearance_m", "min_clearance_centre_m")


def clearance_figures(run: RunData, opt: AnalysisOptions, out: FigureSheet,
                      occupancy: Optional[OccupancyMap]) -> None:
    traj = trajectory(run)
    if occupancy is None:
        out.miss(CLEARANCE_KEYS, "no map given (--map)")
        return
    if traj is None or len(traj) < 1:
        out.miss(CLEARANCE_KEYS, "no trajectory")
        return
    tg, pose, valid = resample_pose(traj, opt.sample_rate, opt.gap)
    in_map, ok, why = trajectory_in(occupancy.frame, run, tg, pose, traj.frame)
    alt = run.fallback_pose
    if in_map is None and alt is not None and len(alt) >= 1 and alt.frame == occupancy.frame:
        tg, in_map, valid = resample_pose(alt, opt.sample_rate, opt.gap)
        ok = np.ones(len(tg), bool)
    if in_map is None:
        out.miss(CLEARANCE_KEYS, why)
        return
    sel = valid & ok
    poses = in_map[sel]
    centre, inside = occupancy.clearance(poses[:, :2])
    if not inside.any():
        out.miss(CLEARANCE_KEYS, "the trajectory is entirely off the map")
        return
    if not inside.all():
        out.problems.append(f"clearance: {int((~inside).sum())} trajectory sample(s) off the "
                            f"map ignored")
    f = out.fig
    f["min_clearance_centre_m"] = float(np.nanmin(centre))
    if opt.footprint is None:
        f["min_clearance_m"] = f["min_clearance_centre_m"]
        return
    outline = footprint_outline(*opt.footprint, spacing=occupancy.resolution / 2)
    c, _ = occupancy.clearance(apply(poses[:, None, :], outline[None, :, :]).reshape(-1, 2))
    c = c.reshape(len(poses), -1)
    if not np.isfinite(c).any():
        out.miss(["min_clearance_m"], "the footprint is entirely off the map")
        return
    f["min_clearance_m"] = float(np.nanmin(c))
    out.series.update(clear_t=tg[sel], clear=np.nanmin(c, axis=1))
