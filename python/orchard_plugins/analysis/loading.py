"""Reading a recorded run from a bag: which topic plays which role (the one asked for, else a
guess by name and type), which clock to trust (header stamps or record time), and the cleaning
of each series (NaN rows, order, duplicate stamps), every fix a problem line."""
from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..bagio import (ODOMETRY, PATH, POSE_STAMPED, POSE_WITH_COV, TF_MESSAGE, TWIST,
                     TWIST_STAMPED, BagReader, TopicData)
from .options import AnalysisOptions
from .run import Plan, RunData, Series

__all__ = ["load_run", "AMCL_POSE", "PLAN_TOPIC_CANDIDATES"]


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
