"""The paper's tracking figures from a recorded run (Xu et al., Figs. 8, 9, 11, 12).

:func:`analyze_bag` reads a ROS 1 / ROS 2 bag (bagio), :func:`analyze_run` computes the figures
from arrays (so the simulator can use it without a bag). Every figure that cannot be computed
soundly is ``None`` with its reason in ``AnalysisResult.missing``; every doubtful input is a line
in ``AnalysisResult.problems``. Definitions: docs/analysis.md and docs/benchmark_definition.md.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import ClassVar, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy import signal

from ..bagio import (ODOMETRY, PATH, POSE_STAMPED, POSE_WITH_COV, TF_MESSAGE, TWIST,
                     TWIST_STAMPED, BagReader, TopicData)
from ..se2 import apply, compose
from .mapio import OccupancyMap, footprint_outline, load_map
from .metrics import count_oscillations, cumulative_distance, lateral_errors, project_to_path
from .tf2d import TransformBuffer2D

__all__ = ["AnalysisOptions", "AnalysisResult", "RunData", "Series", "Plan", "analyze_bag",
           "analyze_run", "load_run", "FIGURE_KEYS", "PLAN_TOPIC_CANDIDATES"]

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

#: AMCL's pose estimate: the trajectory when odometry cannot be moved into the plan frame.
AMCL_POSE = "/amcl_pose"

#: Global plan topics tried, in order, when --plan-topic is not given.
PLAN_TOPIC_CANDIDATES = (
    "/move_base/ImprovedAStarPlanner/plan",
    "/move_base/NavfnROS/plan",
    "/move_base/GlobalPlanner/plan",
    "/move_base/TrajectoryPlannerROS/global_plan",
    "/plan",
)


@dataclass
class AnalysisOptions:
    """Options of the analysis (CLI flags of ``orchard-nav analyze``, same names)."""

    plan_topic: Optional[str] = None        #: global plan (nav_msgs/Path); None: auto
    odom_topic: str = "/odom"               #: nav_msgs/Odometry (twist = actual v, w)
    cmd_topic: str = "/cmd_vel"             #: geometry_msgs/Twist(Stamped) commands
    pose_topic: Optional[str] = None        #: trajectory from this pose topic instead of odom+tf
    map_path: Optional[str] = None          #: map_server YAML, for the clearance figures
    waypoints: Optional[np.ndarray] = None  #: (K, 2) key points [m] in the plan frame
    n_waypoints: int = 20                   #: key points evenly spaced along the first plan
    sample_rate: float = 10.0               #: [Hz] trajectory sampling (docs/benchmark_definition.md: 10 Hz)
    max_latency: float = 1.0                #: [s] largest command latency searched
    latency_step: float = 0.005             #: [s] grid of the cross-correlation
    cmd_timeout: float = 0.5                #: [s] a command older than this no longer holds
    gap: float = 0.5                        #: [s] trajectory gaps longer than this are not sampled
    tf_tolerance: float = 1.0               #: [s] hold of a tf edge beyond its recorded span
    stop_speed: float = 0.02                #: [m/s] below this the robot is stopped
    stop_min_duration: float = 0.5          #: [s] shortest stop counted
    oscillation_threshold: float = 0.05     #: [rad/s] docs/benchmark_definition.md dead band
    new_goal_distance: float = 0.25         #: [m] plan end moved more than this: a new goal
    footprint: Optional[Tuple[float, float]] = (0.60, 0.50)  #: [m] length, width; None: centre
    time_source: str = "auto"               #: 'auto', 'header' or 'record'
    progress: bool = True                   #: tqdm bars on long bags

    #: Upper bounds of what a user can type (validate() refuses more, before reading the bag).
    MAX_SAMPLE_RATE: ClassVar[float] = 1000.0   #: [Hz] odometry is rarely recorded faster
    MAX_WAYPOINTS: ClassVar[int] = 10_000       #: key points
    MAX_LATENCY_LAGS: ClassVar[int] = 100_000   #: max_latency / latency_step
    MIN_LATENCY_STEP: ClassVar[float] = 1e-3    #: [s] the correlation grid spans the whole bag

    def validate(self) -> None:
        for name in ("sample_rate", "max_latency", "latency_step", "cmd_timeout", "gap",
                     "tf_tolerance", "stop_min_duration", "new_goal_distance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        for name in ("stop_speed", "oscillation_threshold"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if self.latency_step > self.max_latency:
            raise ValueError("latency_step must not exceed max_latency")
        if self.sample_rate > self.MAX_SAMPLE_RATE:
            raise ValueError(f"sample_rate must be <= {self.MAX_SAMPLE_RATE:g} Hz, got {self.sample_rate!r}")
        if self.latency_step < self.MIN_LATENCY_STEP:
            raise ValueError(f"latency_step must be >= {self.MIN_LATENCY_STEP:g} s, got {self.latency_step!r}")
        if self.max_latency / self.latency_step > self.MAX_LATENCY_LAGS:
            raise ValueError(f"max_latency must be <= {self.MAX_LATENCY_LAGS * self.latency_step:g} s "
                             f"({self.MAX_LATENCY_LAGS} steps of latency_step {self.latency_step:g} s), "
                             f"got {self.max_latency!r}")
        if int(self.n_waypoints) < 1:
            raise ValueError("n_waypoints must be >= 1")
        if int(self.n_waypoints) > self.MAX_WAYPOINTS:
            raise ValueError(f"n_waypoints must be <= {self.MAX_WAYPOINTS}, got {self.n_waypoints!r}")
        if self.time_source not in ("auto", "header", "record"):
            raise ValueError("time_source must be 'auto', 'header' or 'record'")
        if self.footprint is not None:
            if len(self.footprint) != 2 or not all(math.isfinite(v) and v > 0
                                                   for v in self.footprint):
                raise ValueError("footprint must be (length, width) > 0")
        if self.waypoints is not None:
            wp = np.asarray(self.waypoints, dtype=np.float64)
            if wp.ndim != 2 or wp.shape[1] != 2 or len(wp) == 0 or not np.all(np.isfinite(wp)):
                raise ValueError("waypoints must be a non-empty finite (K, 2) array")


@dataclass
class Series:
    """A time series after cleaning: times [s] (sorted, unique) and columns."""

    name: str
    t: np.ndarray
    cols: Dict[str, np.ndarray]
    frame: str = ""

    def __len__(self) -> int:
        return int(self.t.size)

    def __getitem__(self, key):
        return self.cols[key]


@dataclass
class Plan:
    t: float                 # [s] when it came in force
    frame: str
    poses: np.ndarray        # (N, 3)


@dataclass
class RunData:
    """What the analysis uses of a recording, already on one time base."""

    odom: Optional[Series] = None      # x, y, yaw, v, w in odom.frame
    cmd: Optional[Series] = None       # v, w
    pose: Optional[Series] = None      # x, y, yaw in pose.frame (the --pose-topic)
    fallback_pose: Optional[Series] = None   # /amcl_pose, used when odometry cannot be moved
    plans: List[Plan] = field(default_factory=list)
    tf: TransformBuffer2D = field(default_factory=TransformBuffer2D)
    topics: Dict[str, str] = field(default_factory=dict)     # role -> topic used
    time_base: str = "record"
    problems: List[str] = field(default_factory=list)
    missing_inputs: Dict[str, str] = field(default_factory=dict)   # role -> why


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


# =============================================================================================
# Loading
# =============================================================================================

def _norm_topic(topic: Optional[str]) -> Optional[str]:
    if topic is None or topic == "":
        return None
    return topic if topic.startswith("/") else "/" + topic


def _clean(name: str, t: np.ndarray, cols: Dict[str, np.ndarray], problems: List[str],
           frame: str = "") -> Series:
    """Drops non-finite rows, sorts by time, keeps the last of equal times; each fix is a
    problem line naming the topic."""
    t = np.asarray(t, dtype=np.float64)
    ok = np.isfinite(t)
    for v in cols.values():
        ok &= np.isfinite(v)
    if not np.all(ok):
        problems.append(f"{name}: {int((~ok).sum())} message(s) with NaN/inf values or times "
                        f"dropped")
        t = t[ok]
        cols = {k: v[ok] for k, v in cols.items()}
    if t.size > 1:
        back = int(np.count_nonzero(np.diff(t) < 0))
        if back:
            problems.append(f"{name}: timestamps not in order ({back} step(s) back in time): "
                            f"sorted")
            order = np.argsort(t, kind="stable")
            t = t[order]
            cols = {k: v[order] for k, v in cols.items()}
        keep = np.append(np.diff(t) > 0, True)
        dup = int(np.count_nonzero(~keep))
        if dup:
            problems.append(f"{name}: {dup} duplicate timestamp(s): kept the last message of each")
            t = t[keep]
            cols = {k: v[keep] for k, v in cols.items()}
    return Series(name, t, cols, frame)


def _pick_topic(role: str, wanted: Optional[str], bag_topics: Dict[str, Tuple[str, int]],
                types: Sequence[str], explicit: bool, run: RunData,
                candidates: Sequence[str] = ()) -> Optional[str]:
    """The topic used for ``role``: the one asked for, else (when not given explicitly) a
    candidate or the only topic of a fitting type."""
    if wanted is not None and wanted in bag_topics:
        typ = bag_topics[wanted][0]
        if typ not in types:
            run.missing_inputs[role] = f"{wanted} is {typ}, expected {' or '.join(types)}"
            run.problems.append(f"{role}: topic {wanted} has type {typ}, expected "
                                f"{' or '.join(types)}")
            return None
        return wanted
    if explicit:
        run.missing_inputs[role] = f"topic {wanted} is not in the bag"
        run.problems.append(f"{role}: topic {wanted} is not in the bag")
        return None
    for c in candidates:
        if c in bag_topics and bag_topics[c][0] in types:
            return c
    fit = sorted(t for t, (typ, _) in bag_topics.items() if typ in types)
    if role == "plan":
        fit = [t for t in fit if "local" not in t and t.endswith("plan")]
    if len(fit) == 1:
        if wanted is not None:
            run.problems.append(f"{role}: {wanted} is not in the bag; using {fit[0]}")
        return fit[0]
    why = (f"no {' / '.join(types)} topic in the bag" if not fit else
           f"{wanted or 'no default'} is not in the bag and several topics fit "
           f"({', '.join(fit)}): choose one")
    run.missing_inputs[role] = why
    run.problems.append(f"{role}: {why}")
    return None


def _choose_time_base(data: Dict[str, TopicData], stamped: Sequence[str], source: str,
                      problems: List[str]) -> str:
    if source in ("header", "record"):
        return source
    for topic in stamped:
        d = data.get(topic)
        if d is None or len(d) == 0:
            continue
        ok = np.isfinite(d.stamp) & (d.stamp > 0)
        if not ok.any():
            continue
        offset = float(np.median(d.t[ok] - d.stamp[ok]))
        if abs(offset) > 0.5:
            problems.append(f"time: header stamps of {topic} are {offset:+.2f} s from the record "
                            f"time (a different clock?): using record time for every topic")
            return "record"
    return "header"


def _times(d: TopicData, base: str, problems: List[str]) -> np.ndarray:
    if base == "record" or not np.isfinite(d.stamp).any():
        return d.t
    # a zero stamp is "not set", unless the record time is zero too (a run starting at t = 0)
    zero = ~np.isfinite(d.stamp) | ((d.stamp <= 0) & (d.t > 0.5))
    if zero.all():
        problems.append(f"{d.topic}: header stamps are zero: using record time")
        return d.t
    if zero.any():
        problems.append(f"{d.topic}: {int(zero.sum())} zero header stamp(s): record time used "
                        f"for those")
        return np.where(zero, d.t, d.stamp)
    return d.stamp


def load_run(path, options: Optional[AnalysisOptions] = None) -> RunData:
    """Reads the topics the analysis needs from a bag into a :class:`RunData`.

    Raises:
        BagError: the file is not a readable bag.
    """
    opt = options or AnalysisOptions()
    run = RunData()
    with BagReader(path) as bag:
        topics = bag.topics
        if not topics or bag.message_count == 0:
            run.problems.append(f"{path}: the bag is empty (no messages)")
            run.missing_inputs["bag"] = "the bag is empty"
            return run
        odom_t = _pick_topic("odometry", _norm_topic(opt.odom_topic), topics, (ODOMETRY,),
                             False, run)
        cmd_t = _pick_topic("commands", _norm_topic(opt.cmd_topic), topics,
                            (TWIST, TWIST_STAMPED), False, run)
        plan_t = _pick_topic("plan", _norm_topic(opt.plan_topic), topics, (PATH,),
                             opt.plan_topic is not None, run, PLAN_TOPIC_CANDIDATES)
        pose_t = None
        if opt.pose_topic:
            pose_t = _pick_topic("pose", _norm_topic(opt.pose_topic), topics,
                                 (POSE_WITH_COV, POSE_STAMPED, ODOMETRY), True, run)
        tf_topics = [t for t in ("/tf", "/tf_static") if t in topics
                     and topics[t][0] == TF_MESSAGE]
        fallback_t = None
        if not opt.pose_topic and topics.get(AMCL_POSE, ("",))[0] == POSE_WITH_COV:
            fallback_t = AMCL_POSE     # read too: the trajectory if /tf cannot place odometry
        wanted = [t for t in (odom_t, cmd_t, plan_t, pose_t, fallback_t) if t] + tf_topics
        data = bag.read(wanted, progress=opt.progress)
    for role, topic in (("odometry", odom_t), ("commands", cmd_t), ("plan", plan_t),
                        ("pose", pose_t)):
        if topic:
            run.topics[role] = topic
            if len(data.get(topic, ())) == 0:
                run.problems.append(f"{role}: topic {topic} has no messages")
                run.missing_inputs[role] = f"{topic} has no messages"
    base = _choose_time_base(data, [t for t in (odom_t, pose_t, plan_t) if t],
                             opt.time_source, run.problems)
    run.time_base = base
    if odom_t and len(data.get(odom_t, ())):
        d = data[odom_t]
        run.odom = _clean(odom_t, _times(d, base, run.problems),
                          {k: d[k] for k in ("x", "y", "yaw", "v", "w")}, run.problems, d.frame)
    if cmd_t and len(data.get(cmd_t, ())):
        d = data[cmd_t]
        t = d.t if d.msgtype == TWIST else _times(d, base, run.problems)
        run.cmd = _clean(cmd_t, t, {"v": d["v"], "w": d["w"]}, run.problems)
    if pose_t and len(data.get(pose_t, ())):
        d = data[pose_t]
        run.pose = _clean(pose_t, _times(d, base, run.problems),
                          {k: d[k] for k in ("x", "y", "yaw")}, run.problems, d.frame)
    if fallback_t and len(data.get(fallback_t, ())):
        d = data[fallback_t]
        run.fallback_pose = _clean(fallback_t, _times(d, base, []),
                                   {k: d[k] for k in ("x", "y", "yaw")}, [], d.frame)
    if plan_t and len(data.get(plan_t, ())):
        d = data[plan_t]
        t = _times(d, base, run.problems)
        order = np.argsort(t, kind="stable")
        if np.any(np.diff(t) < 0):
            run.problems.append(f"{plan_t}: plan timestamps not in order: sorted")
        for i in order:
            poses = d.items[i]
            if not np.all(np.isfinite(poses)):
                run.problems.append(f"{plan_t}: a plan at t={t[i]:.2f} s has NaN/inf poses: "
                                    f"ignored")
                continue
            frame = d.frame_ids[i] if i < len(d.frame_ids) else d.frame
            run.plans.append(Plan(float(t[i]), frame, poses))
    for topic in tf_topics:
        d = data.get(topic)
        if d is None:
            continue
        static = topic == "/tf_static"
        for rec_t, rows in zip(d.t, d.items):
            for parent, child, stamp, x, y, yaw in rows:
                ts = rec_t if (base == "record" or not stamp > 0) else stamp
                run.tf.add(parent, child, ts, x, y, yaw, static=static)
    run.tf.tolerance = opt.tf_tolerance
    return run


# =============================================================================================
# Figures
# =============================================================================================

def _resample_pose(s: Series, rate: float, gap: float):
    """Trajectory at ``rate`` [Hz]: times, (N, 3) poses, valid mask (False inside gaps)."""
    if len(s) < 2:
        return s.t.copy(), np.column_stack([s["x"], s["y"], s["yaw"]]), np.ones(len(s), bool)
    tg = np.arange(s.t[0], s.t[-1] + 1e-9, 1.0 / rate)
    yaw = np.unwrap(s["yaw"])
    pose = np.column_stack([np.interp(tg, s.t, s["x"]), np.interp(tg, s.t, s["y"]),
                            np.interp(tg, s.t, yaw)])
    i = np.clip(np.searchsorted(s.t, tg), 1, len(s) - 1)
    valid = (s.t[i] - s.t[i - 1]) <= gap
    return tg, pose, valid


def _hold(t_src: np.ndarray, values: np.ndarray, t: np.ndarray, timeout: float):
    """Zero-order hold of ``values`` at times ``t``; mask False before the first sample or when
    the held sample is older than ``timeout``."""
    i = np.searchsorted(t_src, t, side="right") - 1
    ok = i >= 0
    ic = np.clip(i, 0, len(t_src) - 1)
    ok &= (t - t_src[ic]) <= timeout
    return values[ic], ok


def estimate_latency(cmd: Series, odom: Series, opt: AnalysisOptions):
    """Command latency [s] by cross-correlation: on a grid of ``latency_step`` the commands are
    held (zero-order) and the odometry twist interpolated linearly; the lag L in
    [0, max_latency] maximising the Pearson correlation of cmd(t) with odom(t + L), averaged over
    v and w (a channel that does not vary is left out), is the latency. Its resolution is the
    grid step and, for steps in the twist, half an odometry period.

    Returns (L or None, peak correlation or None, reason when L is None)."""
    t0, t1 = max(cmd.t[0], odom.t[0]), min(cmd.t[-1], odom.t[-1])
    step = opt.latency_step
    if t1 - t0 < 4 * opt.max_latency:
        return None, None, (f"commands and odometry overlap {max(t1 - t0, 0):.1f} s, "
                            f"less than 4 x max_latency")
    grid = np.arange(t0, t1, step)
    nlag = int(round(opt.max_latency / step))
    n = grid.size
    score = np.zeros(nlag + 1)
    used = 0
    for key, eps in (("v", 1e-3), ("w", 1e-3)):
        c = cmd[key][np.clip(np.searchsorted(cmd.t, grid, side="right") - 1, 0, len(cmd) - 1)]
        o = np.interp(grid, odom.t, odom[key])
        if np.std(c) <= eps or np.std(o) <= eps:
            continue
        c = c - c.mean()
        o = o - o.mean()
        c1 = np.concatenate([[0.0], np.cumsum(c)])
        c2 = np.concatenate([[0.0], np.cumsum(c * c)])
        o1 = np.concatenate([[0.0], np.cumsum(o)])
        o2 = np.concatenate([[0.0], np.cumsum(o * o)])
        lags = np.arange(nlag + 1)
        m = n - lags
        # sum_k c[k] o[k + lag] for every lag at once (FFT), then the windowed Pearson r
        dots = signal.correlate(o, c, mode="full", method="fft")[n - 1:n + nlag]
        sa, saa = c1[m], c2[m]
        sb, sbb = o1[n] - o1[lags], o2[n] - o2[lags]
        cov = dots - sa * sb / m
        var = (saa - sa * sa / m) * (sbb - sb * sb / m)
        score += np.where(var > 0, cov / np.sqrt(np.where(var > 0, var, 1.0)), 0.0)
        used += 1
    if not used:
        return None, None, "commands or odometry twist do not vary: no latency to estimate"
    score /= used
    k = int(np.argmax(score))
    peak = float(score[k])
    if peak < 0.3:
        return None, peak, f"weak correlation of commands and odometry ({peak:.2f} < 0.3)"
    if k == nlag:
        return None, peak, f"correlation still rising at max_latency = {opt.max_latency} s"
    return k * step, peak, None


def _stops(t: np.ndarray, speed: np.ndarray, opt: AnalysisOptions):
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


def _count_replans(plans: List[Plan], opt: AnalysisOptions):
    """(re-plans, goals): a plan is new when it differs from the previous one; a new plan whose
    end point moved more than new_goal_distance is for a new goal, otherwise a re-plan."""
    real = [p for p in plans if len(p.poses)]
    if not real:
        return 0, 0
    replans, goals = 0, 1
    prev = real[0].poses
    for p in real[1:]:
        cur = p.poses
        if cur.shape == prev.shape and np.allclose(cur, prev, atol=1e-6):
            continue
        if np.hypot(*(cur[-1, :2] - prev[-1, :2])) > opt.new_goal_distance:
            goals += 1
        else:
            replans += 1
        prev = cur
    return replans, goals


def _trajectory_in(frame: str, run: RunData, tg: np.ndarray, pose: np.ndarray,
                   traj_frame: str):
    """(poses in ``frame``, valid mask, reason-if-None)."""
    if traj_frame == frame:
        return pose, np.ones(len(tg), bool), None
    tr, ok = run.tf.lookup(frame, traj_frame, tg)
    if tr is None:
        frames = sorted(run.tf.frames)
        have = ", ".join(f"{a}->{b}" for a, b in run.tf.edges()) or "none"
        return None, ok, (f"plan frame '{frame}' differs from trajectory frame '{traj_frame}' "
                          f"and /tf has no transform between them (tf edges: {have})"
                          + ("" if frames else "; record /tf or pass --pose-topic /amcl_pose"))
    if not ok.any():
        return None, ok, (f"the {frame} <- {traj_frame} transform in /tf does not cover the "
                          f"trajectory's time span")
    return compose(tr, pose), ok, None


TRACK_KEYS = ("mean_tracking_error_m", "max_tracking_error_m", "p95_tracking_error_m",
              "distance_weighted_mean_tracking_error_m", "tracking_samples",
              "mean_waypoint_error_m", "max_waypoint_error_m")
VELOCITY_KEYS = ("linear_velocity_tracking_error_mps", "angular_velocity_tracking_error_radps",
                 "linear_velocity_tracking_error_latency_compensated_mps",
                 "angular_velocity_tracking_error_latency_compensated_radps",
                 "command_latency_s", "command_latency_correlation")
CLEARANCE_KEYS = ("min_clearance_m", "min_clearance_centre_m")


class _Figures:
    """What the figure groups below fill in: values, reasons of the missing ones, problems,
    plot series."""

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


def _trajectory(run: RunData) -> Optional[Series]:
    return run.pose if run.pose is not None and len(run.pose) else run.odom


def _distance_duration(run: RunData, opt: AnalysisOptions, out: _Figures):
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
    tg, p, _ = _resample_pose(src, opt.sample_rate, opt.gap)
    cum = cumulative_distance(p[:, :2])
    out.fig["distance_m"] = float(cum[-1])
    return tg, cum


def _key_points(ref: Plan, opt: AnalysisOptions) -> np.ndarray:
    """--waypoints, or n_waypoints evenly spaced by arc length along ``ref`` (ends included)."""
    if opt.waypoints is not None:
        return np.asarray(opt.waypoints, dtype=np.float64)
    arc = cumulative_distance(ref.poses[:, :2])
    s = np.linspace(0.0, arc[-1], int(opt.n_waypoints))
    return np.column_stack([np.interp(s, arc, ref.poses[:, 0]), np.interp(s, arc, ref.poses[:, 1])])


def _tracking(run: RunData, opt: AnalysisOptions, out: _Figures, odo) -> Tuple:
    """Tracking error to the plan in force and key-point errors; returns (key points, their
    errors) or (None, None)."""
    traj = _trajectory(run)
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
    tg, pose, valid = _resample_pose(traj, opt.sample_rate, opt.gap)
    gaps = int(np.count_nonzero(~valid))
    if gaps:
        out.problems.append(f"trajectory: {gaps} sample(s) inside gaps > {opt.gap} s of "
                            f"{traj.name} skipped")
    in_plan, ok, why = _trajectory_in(pframe, run, tg, pose, traj.frame)
    alt = run.fallback_pose
    if in_plan is None and alt is not None and len(alt) >= 2 and alt.frame == pframe:
        out.problems.append(f"tracking: {why}; using {alt.name} (frame '{alt.frame}') as the "
                            f"trajectory instead")
        traj = alt
        tg, pose, valid = _resample_pose(traj, opt.sample_rate, opt.gap)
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
    wp = _key_points(next(p for p in usable if len(p.poses)), opt)
    wpe = lateral_errors(wp, driven)
    out.fig["mean_waypoint_error_m"] = float(wpe.mean())
    out.fig["max_waypoint_error_m"] = float(wpe.max())
    return wp, wpe


def _replan_figures(run: RunData, opt: AnalysisOptions, out: _Figures) -> None:
    if run.plans:
        out.fig["replans"], out.fig["goals"] = _count_replans(run.plans, opt)
        out.fig["plan_messages"] = len(run.plans)
    else:
        out.miss(["replans", "goals", "plan_messages"],
                 f"no global plan: {run.missing_inputs.get('plan', 'no plan messages')}")


def _velocity_figures(run: RunData, opt: AnalysisOptions, out: _Figures) -> None:
    """Oscillations, velocity tracking errors, command latency."""
    cmd, odom, f = run.cmd, run.odom, out.fig
    if cmd is None or len(cmd) == 0:
        out.miss(VELOCITY_KEYS + ("oscillations", "oscillations_per_10m"),
                 f"no commands: {run.missing_inputs.get('commands', 'no command messages')}")
        return
    f["oscillations"] = count_oscillations(cmd["w"], opt.oscillation_threshold)
    dist = f["distance_m"]
    if dist is not None and dist >= 0.5:
        f["oscillations_per_10m"] = f["oscillations"] * 10.0 / dist
    elif dist is not None:
        out.miss(["oscillations_per_10m"], f"the robot travelled only {dist:.2f} m")
    out.series.update(cmd_t=cmd.t, cmd_v=cmd["v"], cmd_w=cmd["w"])
    if odom is None or len(odom) < 2:
        out.miss(VELOCITY_KEYS, "no odometry twist: "
                 + run.missing_inputs.get("odometry", "fewer than 2 odometry messages"))
        return

    def errors(shift: float):
        """mean |cmd(t - shift) - odom(t)| for v and w, or None without any pair."""
        t = odom.t - shift
        cv, ok = _hold(cmd.t, cmd["v"], t, opt.cmd_timeout)
        cw, _ = _hold(cmd.t, cmd["w"], t, opt.cmd_timeout)
        ok &= t <= cmd.t[-1] + opt.cmd_timeout
        if not ok.any():
            return None
        return (float(np.abs(cv[ok] - odom["v"][ok]).mean()),
                float(np.abs(cw[ok] - odom["w"][ok]).mean()))

    raw = errors(0.0)
    if raw is None:
        out.miss(VELOCITY_KEYS, "no odometry sample while a command was in force "
                 f"(cmd_timeout {opt.cmd_timeout} s)")
        return
    f["linear_velocity_tracking_error_mps"], f["angular_velocity_tracking_error_radps"] = raw
    lat, corr, why = estimate_latency(cmd, odom, opt)
    f["command_latency_correlation"] = corr
    comp = ["linear_velocity_tracking_error_latency_compensated_mps",
            "angular_velocity_tracking_error_latency_compensated_radps"]
    if lat is None:
        out.miss(["command_latency_s"] + comp, why)
        if corr is None:
            out.miss(["command_latency_correlation"], why)
        return
    f["command_latency_s"] = float(lat)
    shifted = errors(lat)
    if shifted is None:
        out.miss(comp, "no odometry sample while a shifted command was in force")
    else:
        f[comp[0]], f[comp[1]] = shifted


def _stop_figures(run: RunData, opt: AnalysisOptions, out: _Figures, odo) -> None:
    odom = run.odom
    if odom is not None and len(odom):
        out.series.update(odom_t=odom.t, odom_v=odom["v"], odom_w=odom["w"])
        out.fig["stops"], out.fig["stopped_time_s"] = _stops(odom.t, np.abs(odom["v"]), opt)
    elif odo is not None and len(odo[0]) > 1:          # speed from the pose topic
        out.fig["stops"], out.fig["stopped_time_s"] = _stops(odo[0], np.gradient(odo[1], odo[0]),
                                                             opt)


def _clearance_figures(run: RunData, opt: AnalysisOptions, out: _Figures,
                       occupancy: Optional[OccupancyMap]) -> None:
    traj = _trajectory(run)
    if occupancy is None:
        out.miss(CLEARANCE_KEYS, "no map given (--map)")
        return
    if traj is None or len(traj) < 1:
        out.miss(CLEARANCE_KEYS, "no trajectory")
        return
    tg, pose, valid = _resample_pose(traj, opt.sample_rate, opt.gap)
    in_map, ok, why = _trajectory_in(occupancy.frame, run, tg, pose, traj.frame)
    alt = run.fallback_pose
    if in_map is None and alt is not None and len(alt) >= 1 and alt.frame == occupancy.frame:
        tg, in_map, valid = _resample_pose(alt, opt.sample_rate, opt.gap)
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


def analyze_run(run: RunData, options: Optional[AnalysisOptions] = None,
                occupancy: Optional[OccupancyMap] = None) -> AnalysisResult:
    """Computes the figures of :data:`FIGURE_KEYS` from a :class:`RunData`."""
    opt = options or AnalysisOptions()
    opt.validate()
    out = _Figures(run.problems)
    odo = _distance_duration(run, opt, out)
    wp, wpe = _tracking(run, opt, out, odo)
    _replan_figures(run, opt, out)
    _velocity_figures(run, opt, out)
    _stop_figures(run, opt, out, odo)
    _clearance_figures(run, opt, out, occupancy)
    traj = out.trajectory or _trajectory(run)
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
    if opt.map_path:
        result.inputs["map"] = str(opt.map_path)
    return result
