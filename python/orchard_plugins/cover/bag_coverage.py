"""Coverage of a real run from its bag: ``orchard-nav analyze RUN.bag --route DIR/route.json``.

The trajectory is the analysis's (``analysis.loading``): the ``--pose-topic`` (e.g.
``/amcl_pose``), else odometry moved into the route's frame (``--route-frame``, default
``map``) through ``/tf``, sampled at ``--sample-rate`` with its gaps left out. The tool state is
the recorded ``std_msgs/Bool`` of ``--tool-topic`` (``orchard_cover_node``'s ``~tool``), held
from each message to the next. A bag without it gets the command the route defines instead:
on where the pose is within 0.5 m of a pass, heading along it within 45 deg, at an active
point. Each row's coverage is then the simulator report's (``coverage.row_coverage``).

A route that cannot be measured, or that is not the one the run drove, gives no report (exit 2,
one line naming the reason): route.json not JSON or not a drivable route (``progress.check_route``:
found before the bag is read); the cover node's latched ``~route`` in the bag differing from the
route's poses; or, without it, a trajectory less than half of which lies within 1 m of the
route (another block's route.json). Between half and 90 % it is said among the problems, and
so is a recorded tool command that agrees with the route's on less than 80 % of the samples
where either is on (the same block's route for another tool side).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional

import numpy as np

from .coverage import row_coverage
from .route import Route, route_from_dict

__all__ = ["TOOL_TOPIC", "ROUTE_TOPIC", "BagCoverage", "RouteReport", "tool_from_route", "tool_from_messages",
           "coverage_from_bag", "route_match", "analyze_route"]

#: the cover node's tool command
TOOL_TOPIC = "/orchard_cover_node/tool"
#: the cover node's route (nav_msgs/Path, latched: every segment's poses in order)
ROUTE_TOPIC = "/orchard_cover_node/route"
#: a run follows its route when this share of its trajectory lies within ``FOLLOW_DISTANCE``
FOLLOW_REFUSE, FOLLOW_WARN, FOLLOW_DISTANCE = 0.5, 0.9, 1.0
#: below this share of agreement (both on, of either on) between the recorded tool command and
#: the route's, a warning: the same lanes driven for another tool side or order switch it elsewhere
TOOL_AGREE = 0.8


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


def route_match(route_dict: dict, poses: np.ndarray, published: Optional[np.ndarray] = None):
    """(refusal, warning), each None or a sentence: whether the run (``poses`` (N, 3) in the
    route's frame) drove ``route_dict``. ``published``: the cover node's ``~route`` from the bag
    ((M, 3)), which must be the route's poses; without it, the share of ``poses`` within
    ``FOLLOW_DISTANCE`` of the route: below ``FOLLOW_REFUSE`` refused, below ``FOLLOW_WARN``
    warned."""
    ref = np.concatenate([np.asarray(s["poses"], dtype=float).reshape(-1, 3) for s in route_dict["segments"]])
    if published is not None:
        pub = np.asarray(published, dtype=float).reshape(-1, 3)
        if pub.shape[0] != len(ref) or not np.allclose(pub[:, :2], ref[:, :2], atol=1e-3):
            return (f"the bag's {ROUTE_TOPIC} ({pub.shape[0]} poses) is not this route ({len(ref)} poses): "
                    "another job's route.json?"), None
        return None, None
    frac = _share_near(ref, poses)
    near = f"{100 * frac:.0f} % of its trajectory lies within {FOLLOW_DISTANCE:g} m of it"
    if frac < FOLLOW_REFUSE:
        return f"the run does not follow this route: {near} (another job's route.json?)", None
    if frac < FOLLOW_WARN:
        return None, f"the run strays from the route: {near}"
    return None, None


def _share_near(ref: np.ndarray, poses: np.ndarray) -> float:
    """The share of ``poses`` within ``FOLLOW_DISTANCE`` of the polyline through ``ref``'s
    points (filled in every 0.2 m: waypoints are metres apart)."""
    from scipy.spatial import cKDTree
    if not len(poses):
        return 1.0
    pts = [ref[:1, :2]]
    for a, b in zip(ref[:-1, :2], ref[1:, :2]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / 0.2)))
        pts.append(a + np.linspace(0.0, 1.0, n + 1)[1:, None] * (b - a))
    d, _ = cKDTree(np.vstack(pts)).query(np.asarray(poses, dtype=float)[:, :2], distance_upper_bound=FOLLOW_DISTANCE)
    return float(np.isfinite(d).mean())


def coverage_from_bag(bag, route_dict: dict, options, tool_topic: str = TOOL_TOPIC,
                      frame: str = "map", run=None) -> BagCoverage:
    """The coverage of ``route_dict`` (route.json) along the run recorded in ``bag``, with the
    analysis ``options`` (pose topic, sample rate, gap, time source); ``run``: the bag already
    loaded by the analysis (``analysis.loading.load_run``; None: loaded here). Raises
    RouteError when ``route_dict`` is not a drivable route (``progress.check_route``),
    ValueError when the bag has no trajectory in ``frame`` or the run is not along this route
    (``route_match``); BagError when it cannot be read."""
    from ..analysis.loading import load_run
    from ..analysis.trajectory import resample_pose, trajectory, trajectory_in
    from ..bagio import BagReader
    from .progress import check_route
    check_route(route_dict)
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
        got = reader.read([tool_topic, ROUTE_TOPIC])
    msgs = got.get(tool_topic)
    published = got.get(ROUTE_TOPIC)
    published = published.items[-1] if published is not None and published.items else None
    refused, warning = route_match(route_dict, poses[keep], published)
    if refused:
        raise ValueError(refused)
    if warning:
        problems.append(warning)
    if msgs is not None and "data" in msgs.fields and len(msgs):
        on = tool_from_messages(msgs.t, msgs["data"], tg)
        source = tool_topic
        if run.time_base == "header" and (msgs.t[0] > tg[-1] or msgs.t[-1] < tg[0]):
            problems.append(f"{tool_topic}'s record times do not overlap the trajectory's header stamps: "
                            "pass --time-source record")
        mine, rec = tool_from_route(route, poses[keep]), on[keep]
        either = int((mine | rec).sum())
        if either and (mine & rec).sum() / either < TOOL_AGREE:
            problems.append(f"the recorded tool command and this route's agree on {100 * (mine & rec).sum() / either:.0f} % "
                            "of the samples where either is on: is this the route the run drove?")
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


class RouteReport:
    """``orchard-nav analyze ... --route``, in the analysis's three steps: ``check`` the route
    file before the bag is read, ``compute`` the coverage once the analysis has loaded the run
    (before any report is written: a refusal leaves none), ``write`` coverage.yaml and
    coverage.md beside the tracking report. Called whole (args, options, out, run) it does the
    three. Each returns an exit status: 0, or 2 with the reason printed."""

    @staticmethod
    def _fail(msg: str) -> int:
        import sys
        print(f"orchard-nav analyze: {msg}", file=sys.stderr)
        return 2

    def check(self, args) -> int:
        from .progress import read_route_json
        try:
            args.route_dict = read_route_json(args.route)
        except ValueError as err:      # RouteError too
            return self._fail(f"--route: {err}")
        return 0

    def compute(self, args, options, run=None):
        """(BagCoverage, 0), or (None, 2) with the reason printed."""
        from ..bagio import BagError
        from .route import RouteError
        route_dict = getattr(args, "route_dict", None)
        if route_dict is None:
            rc = self.check(args)
            if rc:
                return None, rc
            route_dict = args.route_dict
        try:
            return coverage_from_bag(args.bag, route_dict, options, args.tool_topic, args.route_frame, run), 0
        except (OSError, ValueError, RouteError, BagError) as err:
            return None, self._fail(f"--route {args.route}: {err}")

    def write(self, cov: BagCoverage, out: Path) -> int:
        import yaml
        try:
            out.mkdir(parents=True, exist_ok=True)
            (out / "coverage.yaml").write_text(yaml.safe_dump(cov.to_dict(), sort_keys=False))
            (out / "coverage.md").write_text(cov.table() + "\n")
        except OSError as err:
            return self._fail(f"cannot write the coverage into {out}: {err.strerror or err}")
        print(f"coverage: {out}/coverage.md")
        print(cov.table())
        return 0

    def __call__(self, args, options, out: Path, run=None) -> int:
        cov, rc = self.compute(args, options, run)
        return rc or self.write(cov, Path(out))


#: ``orchard-nav analyze ... --route`` (``analysis.cli.ROUTE_REPORT``)
analyze_route = RouteReport()
