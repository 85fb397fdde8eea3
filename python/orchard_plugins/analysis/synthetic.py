"""A synthetic recorded run whose figures are known by construction, for the analysis tests and
the benchmark (bench/bench_analysis.py).

The robot's commands follow a 60 s cycle (straight, left turn, straight, a 2 s stop, right turn,
a 3-period wiggle of w, straight). The base executes each command ``latency`` seconds late,
exactly (so odometry twist(t) = command(t - latency)); integrating that twist gives the reference
path, which is what the global plans are cut from. The reported pose is the reference pose moved
sideways by ``offset(t) = offset + offset_amplitude * sin(2 pi t / offset_period)`` (left
positive): as long as |offset| is below every turn radius (1 m here), the distance of the pose to
the plan is exactly |offset(t)|. Plans are in ``map``, odometry in ``odom``, joined by a fixed
map -> odom transform on /tf, so the analysis must use tf to get the truth.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Sequence

import numpy as np

from ..bagio import BagWriter
from ..se2 import compose, invert
from .metrics import cumulative_distance

__all__ = ["SyntheticRun", "make_synthetic_run", "write_synthetic_bag", "CYCLE_S"]

CYCLE_S = 60.0
PLAN_TOPIC = "/move_base/ImprovedAStarPlanner/plan"


def _command(tc: np.ndarray, v_op: float, w_turn: float):
    """(v, w) of the 60 s command cycle at times tc [s]."""
    c = np.mod(tc, CYCLE_S)
    v = np.full(tc.shape, v_op)
    w = np.zeros(tc.shape)
    w[(c >= 15) & (c < 20)] = w_turn
    stop = (c >= 30) & (c < 32)
    v[stop] = 0.0
    w[(c >= 40) & (c < 45)] = -w_turn
    wig = (c >= 45) & (c < 51)
    w[wig] = 0.1 * np.sin(2 * np.pi * (c[wig] - 45.0) / 2.0)
    return v, w


@dataclass
class SyntheticRun:
    """Arrays of one synthetic run and its true figures."""

    t_cmd: np.ndarray
    v_cmd: np.ndarray
    w_cmd: np.ndarray
    t_odom: np.ndarray
    ref: np.ndarray              # (N, 3) reference pose in map
    pose_map: np.ndarray         # (N, 3) reported pose in map
    pose_odom: np.ndarray        # (N, 3) reported pose in odom
    v_act: np.ndarray
    w_act: np.ndarray
    offset: np.ndarray           # (N,) signed lateral offset [m], left +
    map_T_odom: np.ndarray       # (3,)
    plans: list                  # [(t, (M, 3) poses)]
    truth: Dict[str, float] = field(default_factory=dict)


def make_synthetic_run(duration: float = 120.0, *, latency: float = 0.1, offset: float = 0.05,
                       offset_amplitude: float = 0.03, offset_period: float = 20.0,
                       v_op: float = 0.3, w_turn: float = 0.3, odom_rate: float = 50.0,
                       cmd_rate: float = 10.0, goal_every: float = 30.0,
                       replan_times: Sequence[float] = (10.0,), plan_spacing: float = 0.05,
                       map_T_odom=(2.0, -1.0, 0.3), t0: float = 1000.0,
                       cmd_lead: float = 0.001) -> SyntheticRun:
    """Builds the run (times start at ``t0`` [s]).

    The base changes its twist on odometry ticks: command k takes effect at tick
    k / cmd_rate + latency (so ``latency`` should be a multiple of 1 / odom_rate). Commands are
    recorded ``cmd_lead`` [s] before their tick so that no command shares a timestamp with an
    odometry message: the true latency, publication to effect, is latency + cmd_lead."""
    n_cmd = int(round(duration * cmd_rate))
    k_cmd = np.arange(n_cmd)
    t_cmd_rel = k_cmd / cmd_rate
    v_cmd, w_cmd = _command(t_cmd_rel, v_op, w_turn)
    n_odom = int(round(duration * odom_rate)) + 1
    t_rel = np.arange(n_odom) / odom_rate
    # command in force at t - latency (zero-order hold, exact tick arithmetic)
    idx = np.floor((t_rel - latency) * cmd_rate + 1e-9).astype(np.int64)
    live = idx >= 0
    idx = np.clip(idx, 0, n_cmd - 1)
    v_act = np.where(live, v_cmd[idx], 0.0)
    w_act = np.where(live, w_cmd[idx], 0.0)
    # exact unicycle integration over each odometry step (twist constant in a step)
    dt = 1.0 / odom_rate
    yaw = np.concatenate([[0.0], np.cumsum(w_act[:-1] * dt)])
    dyaw = w_act[:-1] * dt
    small = np.abs(dyaw) < 1e-12
    safe = np.where(small, 1.0, dyaw)
    sinc = np.where(small, 1.0, np.sin(dyaw / 2) / (safe / 2))
    step = v_act[:-1] * dt * sinc
    mid = yaw[:-1] + dyaw / 2
    x = np.concatenate([[0.0], np.cumsum(step * np.cos(mid))])
    y = np.concatenate([[0.0], np.cumsum(step * np.sin(mid))])
    ref = np.column_stack([x, y, yaw])
    off = offset + offset_amplitude * np.sin(2 * np.pi * t_rel / offset_period)
    pose_map = ref.copy()
    pose_map[:, 0] -= off * np.sin(yaw)
    pose_map[:, 1] += off * np.cos(yaw)
    mTo = np.asarray(map_T_odom, dtype=np.float64)
    pose_odom = compose(invert(mTo)[None, :], pose_map)

    # plans: a new goal every goal_every s (the reference from now to goal_every + 5 s ahead),
    # re-plans at replan_times toward the current goal's end
    arc = cumulative_distance(ref[:, :2])
    uyaw = np.unwrap(ref[:, 2])

    def cut(t_from, t_to):
        i0 = int(np.clip(round(t_from * odom_rate), 0, n_odom - 1))
        i1 = int(np.clip(round(t_to * odom_rate), 0, n_odom - 1))
        s = np.arange(arc[i0], arc[i1], plan_spacing)
        s = np.append(s, arc[i1])
        return np.column_stack([np.interp(s, arc, ref[:, 0]), np.interp(s, arc, ref[:, 1]),
                                np.interp(s, arc, uyaw)])

    events = [(g, "goal") for g in np.arange(0.0, duration, goal_every)]
    events += [(r, "replan") for r in replan_times if r < duration]
    events.sort()
    plans, goal_end = [], 0.0
    n_goals = n_replans = 0
    for te, kind in events:
        if kind == "goal":
            goal_end = min(te + goal_every + 5.0, duration)
            n_goals += 1
        else:
            n_replans += 1
        plans.append((t0 + te, cut(te, goal_end)))

    # truth
    d_grid = np.arange(0.0, duration + 1e-9, 0.1)         # the analysis' 10 Hz sampling
    off_grid = offset + offset_amplitude * np.sin(2 * np.pi * d_grid / offset_period)
    cyc = duration / CYCLE_S
    full = int(np.floor(cyc))
    # lobe signs per cycle: + (left turn), - (right turn), then the wiggle + - + - + -
    lobes = full * 8 + (0 if cyc == full else _partial_lobes(duration - full * CYCLE_S))
    # linear/angular tracking error: mean |cmd(t) - cmd(t - latency)| at odometry times with a
    # command in force
    j_now = np.clip(np.floor(t_rel * cmd_rate + 1e-9).astype(np.int64), 0, n_cmd - 1)
    in_force = t_rel <= t_cmd_rel[-1] + 0.5
    dist = float(cumulative_distance(pose_odom[:, :2])[-1])
    truth = {
        "mean_tracking_error_m": float(np.abs(off_grid).mean()),
        "max_tracking_error_m": float(np.abs(off_grid).max()),
        "p95_tracking_error_m": float(np.percentile(np.abs(off_grid), 95)),
        "command_latency_s": latency + cmd_lead,
        "linear_velocity_tracking_error_mps": float(
            np.abs(v_cmd[j_now] - v_act)[in_force].mean()),
        "angular_velocity_tracking_error_radps": float(
            np.abs(w_cmd[j_now] - w_act)[in_force].mean()),
        "oscillations": max(lobes - 1, 0),
        "stops": int(np.floor((duration - 32.0 - latency) / CYCLE_S)) + 1
        if duration > 32.0 + latency + 1 else 0,
        "stopped_time_per_stop_s": 2.0,
        "replans": n_replans,
        "goals": n_goals,
        "distance_m": dist,
        "duration_s": float(t_rel[-1]) + cmd_lead,
    }
    truth["oscillations_per_10m"] = truth["oscillations"] * 10.0 / dist
    return SyntheticRun(t0 + t_cmd_rel - cmd_lead, v_cmd, w_cmd, t0 + t_rel, ref, pose_map, pose_odom,
                        v_act, w_act, off, mTo, plans, truth)


def _partial_lobes(rest: float) -> int:
    """Lobes of |w| > 0.05 rad/s completed (or entered) in the first ``rest`` s of a cycle."""
    n = 0
    if rest > 15:
        n += 1
    if rest > 40:
        n += 1
    for k in range(6):           # wiggle half-waves start at 45 + k s, |w| > 0.05 after 1/6 s
        if rest > 45 + k + 1.0 / 6.0:
            n += 1
    return n


def write_synthetic_bag(path, run: SyntheticRun, *, scan_rate: float = 0.0, beams: int = 360,
                        tf_rate: float = 10.0, amcl_rate: float = 0.0, overwrite: bool = True,
                        odom_topic: str = "/odom", plan_topic: str = PLAN_TOPIC,
                        with_tf: bool = True, progress: bool = False,
                        odom_stamp_offset: float = 0.0) -> None:
    """Writes the run as a ROS 1 bag: /odom, /cmd_vel, plans, /tf map->odom (+ odom->base_link
    at tf_rate), /tf_static base_link->laser, optionally /scan (constant ranges with a little
    noise, ``beams`` beams at ``scan_rate`` Hz) and /amcl_pose."""
    rng = np.random.default_rng(3)
    t_end = run.t_odom[-1]
    it = range(len(run.t_odom))
    if progress:
        from tqdm import tqdm
        it = tqdm(it, desc="writing odometry", unit="msg", leave=False)
    with BagWriter(path, overwrite=overwrite, sort_buffer_mb=None) as bag:
        if with_tf:
            bag.tf_static(run.t_odom[0], [("base_link", "laser", 0.1, 0.0, 0.0)])
        for i in it:
            t = run.t_odom[i]
            px, py, pyaw = run.pose_odom[i]
            bag.odom(t, px, py, pyaw, run.v_act[i], run.w_act[i], topic=odom_topic,
                     stamp=t + odom_stamp_offset)
        for t, v, w in zip(run.t_cmd, run.v_cmd, run.w_cmd):
            bag.cmd_vel(t, v, w)
        for t, poses in run.plans:
            bag.path(t, plan_topic, poses)
        if with_tf and tf_rate > 0:
            mx, my, myaw = run.map_T_odom
            for t in np.arange(run.t_odom[0], t_end + 1e-9, 1.0 / tf_rate):
                i = min(int(np.searchsorted(run.t_odom, t - 1e-9)), len(run.t_odom) - 1)
                px, py, pyaw = run.pose_odom[i]
                bag.tf(t, [("map", "odom", mx, my, myaw), ("odom", "base_link", px, py, pyaw)])
        if scan_rate > 0:
            inc = 2 * np.pi / beams
            base = np.full(beams, 4.0, dtype=np.float32)
            for t in np.arange(run.t_odom[0], t_end, 1.0 / scan_rate):
                r = base + rng.normal(0.0, 0.04, beams).astype(np.float32)
                bag.scan(t, -np.pi, inc, r, 0.15, 12.0, scan_time=1.0 / scan_rate,
                         time_increment=1.0 / scan_rate / beams)
        if amcl_rate > 0:
            rate = (len(run.t_odom) - 1) / max(run.t_odom[-1] - run.t_odom[0], 1e-9)
            step = max(1, int(round(rate / amcl_rate)))
            for i in range(0, len(run.t_odom), step):
                x, y, yaw = run.pose_map[i]
                bag.pose_with_cov(run.t_odom[i], "/amcl_pose", x, y, yaw,
                                  covariance=[4e-4, 4e-4, 3e-4])
