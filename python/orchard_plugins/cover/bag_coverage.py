"""Coverage of a real run from its bag: ``orchard-nav analyze RUN.bag --route DIR/route.json``.

The trajectory is the analysis's (``analysis.loading``): the ``--pose-topic`` (e.g.
``/amcl_pose``), else odometry moved into the route's frame (``--route-frame``, default
``map``) through ``/tf``, sampled at ``--sample-rate`` with its gaps left out. The tool state is
the recorded ``std_msgs/Bool`` of ``--tool-topic`` (``orchard_cover_node``'s ``~tool``), held
from each message to the next. A bag without it gets the command the route defines instead:
on where the pose is within 0.5 m of a pass, heading along it within 45 deg, at an active
point. Each row's coverage is then the simulator report's (``coverage.row_coverage``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional

import numpy as np

from .coverage import row_coverage
from .route import Route, route_from_dict

__all__ = ["TOOL_TOPIC", "BagCoverage", "tool_from_route", "tool_from_messages", "coverage_from_bag",
           "analyze_route"]

#: the cover node's tool command
TOOL_TOPIC = "/orchard_cover_node/tool"


@dataclass
class BagCoverage:
    rows: List[float]                   #: weeded fraction of each row
    distance_m: float                   #: driven, along the sampled trajectory
    duration_s: float
    route_length_m: float
    tool_source: str                    #: the topic, or "route" (no tool topic in the bag)
    trajectory: str                     #: topic and frame of the trajectory
    samples: int
    problems: List[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"rows": [round(v, 4) for v in self.rows], "min_row_coverage": round(min(self.rows), 4),
                "distance_m": round(self.distance_m, 3), "duration_s": round(self.duration_s, 2),
                "route_length_m": round(self.route_length_m, 3),
                "distance_over_route": round(self.distance_m / self.route_length_m, 4) if self.route_length_m else None,
                "tool_source": self.tool_source, "trajectory": self.trajectory, "samples": self.samples,
                "problems": list(self.problems)}

    def table(self) -> str:
        lines = ["| row | weeded |", "|---|---|"] + [f"| {i} | {100 * v:.1f} % |" for i, v in enumerate(self.rows)]
        d = self.to_dict()
        lines += ["", f"distance {d['distance_m']:.1f} m (route {d['route_length_m']:.1f} m, ratio "
                      f"{d['distance_over_route']}), time {d['duration_s']:.0f} s; trajectory {self.trajectory}, "
                      f"tool from {self.tool_source}"]
        lines += [f"- {p}" for p in self.problems]
        return "\n".join(lines)


def tool_from_route(route: Route, poses: np.ndarray, max_offset: float = 0.5,
                    max_heading: float = math.radians(45)) -> np.ndarray:
    """(N,) the tool command the route defines at ``poses`` (N, 3): the active flag of the
    nearest pass point within ``max_offset`` whose heading there is within ``max_heading`` of
    the pose's (a pass driven back the other way is another pass). A KD-tree over the passes'
    points: a real run has tens of thousands of poses."""
    from scipy.spatial import cKDTree
    poses = np.asarray(poses, dtype=float)
    on = np.zeros(len(poses), dtype=bool)
    if not route.items or not len(poses):
        return on
    pts = np.concatenate([it.points for it in route.items])
    act = np.concatenate([it.active for it in route.items])
    k = min(8, len(pts))     # lanes driven both ways share their points: the nearest few, by heading
    d, j = cKDTree(pts[:, :2]).query(poses[:, :2], k=k, distance_upper_bound=max_offset)
    d, j = d.reshape(len(poses), k), j.reshape(len(poses), k)
    found = np.isfinite(d)
    jj = np.where(found, j, 0)
    dyaw = poses[:, 2, None] - pts[jj, 2]
    ok = found & (np.abs(np.arctan2(np.sin(dyaw), np.cos(dyaw))) <= max_heading)
    first = np.argmax(ok, axis=1)
    hit = ok[np.arange(len(poses)), first]
    on[hit] = act[jj[np.arange(len(poses)), first][hit]]
    return on


def tool_from_messages(t_msg: np.ndarray, value: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(N,) each message's value held until the next one, at times ``t``; off before the first."""
    t_msg, value = np.asarray(t_msg, dtype=float), np.asarray(value, dtype=float)
    i = np.searchsorted(t_msg, np.asarray(t, dtype=float), side="right") - 1
    return np.where(i >= 0, value[np.clip(i, 0, max(len(value) - 1, 0))] > 0.5, False) if len(value) else \
        np.zeros(len(t), dtype=bool)


def coverage_from_bag(bag, route_dict: dict, options, tool_topic: str = TOOL_TOPIC,
                      frame: str = "map", run=None) -> BagCoverage:
    """The coverage of ``route_dict`` (route.json) along the run recorded in ``bag``, with the
    analysis ``options`` (pose topic, sample rate, gap, time source); ``run``: the bag already
    loaded by the analysis (``analysis.loading.load_run``; None: loaded here). Raises
    ValueError when the bag has no trajectory in ``frame``; BagError when it cannot be read."""
    from ..analysis.loading import load_run
    from ..analysis.trajectory import resample_pose, trajectory, trajectory_in
    from ..bagio import BagReader
    route = route_from_dict(route_dict)
    if run is None:
        run = load_run(bag, options)
    traj = trajectory(run)
    if traj is None or len(traj) < 2:
        raise ValueError("the bag has no trajectory (no odometry and no pose topic): nothing to cover")
    tg, pose, valid = resample_pose(traj, options.sample_rate, options.gap)
    poses, ok, why = trajectory_in(frame, run, tg, pose, traj.frame or frame)
    if poses is None:
        raise ValueError(f"no trajectory in the route's frame: {why}")
    keep = valid & ok & np.isfinite(poses).all(axis=1)
    problems = list(run.problems)
    with BagReader(bag) as reader:
        msgs = reader.read([tool_topic]).get(tool_topic)
    if msgs is not None and "data" in msgs.fields and len(msgs):
        on = tool_from_messages(msgs.t, msgs["data"], tg)
        source = tool_topic
        if run.time_base == "header" and (msgs.t[0] > tg[-1] or msgs.t[-1] < tg[0]):
            problems.append(f"{tool_topic}'s record times do not overlap the trajectory's header stamps: "
                            "pass --time-source record")
    else:
        on = tool_from_route(route, poses)
        source = "route"
        problems.append(f"no {tool_topic} (std_msgs/Bool) in the bag: the tool command is the route's")
    p = poses[keep]
    cov = row_coverage(route.rows, p, on[keep], route.tool)
    step = np.hypot(*np.diff(p[:, :2], axis=0).T) if len(p) > 1 else np.zeros(0)
    gaps = np.diff(np.flatnonzero(keep)) > 1 if keep.sum() > 1 else np.zeros(0, dtype=bool)
    dist = float(step[~gaps].sum()) if len(step) else 0.0
    name = f"{traj.name} in {frame}" if traj.frame != frame else f"{traj.name} ({frame})"
    return BagCoverage([float(c) for c in cov], dist, float(tg[keep][-1] - tg[keep][0]) if keep.any() else 0.0,
                       route.length, source, name, int(keep.sum()), problems)


def analyze_route(args, options, out: Path, run=None) -> int:
    """``orchard-nav analyze ... --route``: writes coverage.yaml and coverage.md into ``out``
    and prints the table (``run``: the bag as the analysis loaded it); 0, or 2 with the reason
    when the coverage cannot be computed."""
    import json
    import sys

    import yaml

    from ..bagio import BagError
    from .route import RouteError
    try:
        route_dict = json.loads(Path(args.route).read_text())
        cov = coverage_from_bag(args.bag, route_dict, options, args.tool_topic, args.route_frame, run)
    except (OSError, ValueError, RouteError, BagError) as err:
        print(f"orchard-nav analyze: --route {args.route}: {err}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    (out / "coverage.yaml").write_text(yaml.safe_dump(cov.to_dict(), sort_keys=False))
    (out / "coverage.md").write_text(cov.table() + "\n")
    print(f"coverage: {out}/coverage.md")
    print(cov.table())
    return 0
