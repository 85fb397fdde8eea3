"""The closed loop with test doubles for the planners (a straight-line "global planner" and a
pure-pursuit "local planner"): outcomes and causes, determinism, time limits, bags."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from orchard_plugins.sim import (EpisodeConfig, ObstacleSpec, OrchardSpec, OrchardWorld, build_world,
                                 run_episode)
from orchard_plugins.sim.planners import PlanFailed


class StraightLinePlanners:
    """Test double with the DefaultPlanners interface; knows nothing of obstacles."""

    def __init__(self, speed=0.3, fail=False, fail_goal_x=None, fail_times=0):
        self.speed, self.fail, self.plans, self.scans = speed, fail, 0, 0
        self.fail_goal_x, self.fail_times = fail_goal_x, fail_times

    def reset(self):
        pass

    def plan(self, costmap, start, goal):
        if self.fail:
            raise PlanFailed("no_path", "test double")
        if self.fail_goal_x is not None and abs(goal[0] - self.fail_goal_x) < 1e-9 and self.fail_times > 0:
            self.fail_times -= 1
            raise PlanFailed("no_path", "test double: waypoint not reachable yet")
        self.plans += 1
        n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / 0.05))
        yaw = math.atan2(goal[1] - start[1], goal[0] - start[0])
        return np.column_stack([np.linspace(start[0], goal[0], n), np.linspace(start[1], goal[1], n),
                                np.full(n, yaw)])

    def track(self, scan, pose, static_costmap):
        self.scans += 1
        assert scan.ranges.shape == (360,)
        return []

    def tracks_array(self, tracks):
        return np.zeros((0, 5))

    def compute(self, local_costmap, pose, vel, path, tracks):
        i = int(np.argmin(np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])))
        j = min(i + 10, len(path) - 1)
        a = math.atan2(path[j, 1] - pose[1], path[j, 0] - pose[0]) - pose[2]
        a = math.atan2(math.sin(a), math.cos(a))
        dist = math.hypot(path[-1, 0] - pose[0], path[-1, 1] - pose[1])
        v = min(self.speed, dist) if abs(a) < 0.5 else 0.0
        return SimpleNamespace(v=v, w=max(-1.0, min(1.0, 2.0 * a)), mode="normal",
                               trajectory=np.array([[pose[0], pose[1], pose[2]]]), compute_ms=0.1,
                               lateral_error=float("nan"))


def _cfg(**kw):
    world = OrchardSpec(rows=3, trees_per_row=6)
    w = OrchardWorld(world)
    y = w.alley_y(0)
    base = dict(world=world, route=[(3.0, y, 0.0), (9.0, y, 0.0)], reference_line=w.alley_centerline(0))
    base.update(kw)
    return EpisodeConfig(**base)


def test_short_episode_reaches_goal():
    P = StraightLinePlanners()
    log = run_episode(_cfg(), seed=1, planners=P)
    assert log.outcome == "success" and log.cause == "success"
    assert log.time_to_goal == pytest.approx(6.0 / 0.3, rel=0.2)
    assert log.distance == pytest.approx(6.0, abs=0.3)
    assert np.nanmax(log.lateral_deviation) < 0.1
    assert np.nanmin(log.min_trunk_clearance) > 0.5
    assert P.scans == pytest.approx(log.t[-1] * 8, abs=2)        # 8 Hz scans
    n = len(log.t)
    for a in (log.pose_true, log.pose_est, log.cmd, log.odom_twist, log.decision_ms, log.mode):
        assert len(a) == n
    assert np.allclose(np.diff(log.t), 0.1)
    final = log.pose_true[-1]
    assert math.hypot(final[0] - 9.0, final[1] - log.route[-1][1]) < 0.25


def test_same_seed_identical_log_and_world():
    a = run_episode(_cfg(obstacles=[ObstacleSpec(kind="crosser", meet_time=[2, 4])]), 7,
                    planners=StraightLinePlanners())
    b = run_episode(_cfg(obstacles=[ObstacleSpec(kind="crosser", meet_time=[2, 4])]), 7,
                    planners=StraightLinePlanners())
    for k in ("t", "pose_true", "pose_est", "cmd", "odom_twist", "obstacle_xy", "lateral_deviation",
              "min_trunk_clearance"):
        assert np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True), k
    assert a.cause == b.cause and a.distance == b.distance
    # another "planner configuration" (speed) sees the same world and obstacle draw
    c = _cfg(obstacles=[ObstacleSpec(kind="crosser", meet_time=[2, 4])])
    w1, o1 = build_world(c, 7)
    w2, o2 = build_world(c, 7)
    assert np.array_equal(w1.trunks, w2.trunks) and np.array_equal(o1[0].waypoints, o2[0].waypoints)
    d = run_episode(c, 8, planners=StraightLinePlanners())
    assert not np.array_equal(a.pose_est, d.pose_est[:len(a.pose_est)]) or len(a.t) != len(d.t)


def test_collision_with_parked_obstacle_names_it():
    cfg = _cfg(obstacles=[ObstacleSpec(kind="parked", name="box", x=6.0, radius=0.2)])
    log = run_episode(cfg, 1, planners=StraightLinePlanners())
    assert log.outcome == "collision" and log.cause == "collision:obstacle:box"
    # stopped at contact: the robot front (0.3 m) touches the disc at 6.0 - 0.2
    assert log.pose_true[-1][0] == pytest.approx(6.0 - 0.2 - 0.3, abs=0.05)
    assert np.nanmin(log.min_obstacle_clearance) <= 0.0


def test_collision_with_trunk():
    w = OrchardWorld(OrchardSpec(rows=3, trees_per_row=6))
    y = w.row_y(1)
    log = run_episode(_cfg(route=[(3.0, y + 1.0, -math.pi / 2), (3.0, y - 1.0, -math.pi / 2)]), 1,
                      planners=StraightLinePlanners())
    assert log.cause == "collision:trunk"


def test_timeout_and_no_plan():
    log = run_episode(_cfg(time_limit_s=3.0), 1, planners=StraightLinePlanners())
    assert log.outcome == "timeout" and math.isnan(log.time_to_goal)
    assert log.t[-1] <= 3.0 + 1e-9
    log = run_episode(_cfg(), 1, planners=StraightLinePlanners(fail=True))
    assert log.outcome == "no_plan" and log.cause == "no_plan"


def test_multi_waypoint_route():
    w = OrchardWorld(OrchardSpec(rows=3, trees_per_row=6))
    y0, y1 = w.alley_y(0), w.alley_y(1)
    gx = w.gap_x(2)
    route = [(3.0, y0, 0.0), (gx, y0, float("nan")), (gx, y1, float("nan")), (9.0, y1, 0.0)]
    P = StraightLinePlanners()
    log = run_episode(_cfg(route=route, reference_line=None), 1, planners=P)
    assert log.outcome == "success", log.cause
    assert P.plans >= 3 and set(np.unique(log.waypoint_index)) == {1, 2, 3}
    assert np.nanmax(log.path_distance) < 0.3


@pytest.mark.parametrize("kw,match", [(dict(route=[(0.0, 0.0, 0.0)]), "route"),
                                      (dict(physics_hz=33.0), "physics_hz"),
                                      (dict(time_limit_s=-1.0), "time_limit_s"),
                                      (dict(route=[(0.0, 0.0, 0.0), (np.nan, 1.0, 0.0)]), "route")])
def test_bad_config(kw, match):
    with pytest.raises(ValueError, match=match):
        run_episode(_cfg(**kw), 1, planners=StraightLinePlanners())


def test_from_dict_and_unknown_keys():
    cfg = EpisodeConfig.from_dict({"world": {"rows": 3}, "route": [[3, 3, 0], [9, 3, 0]],
                                   "obstacles": [{"kind": "walker", "x": 8.0}]})
    assert cfg.world.rows == 3 and cfg.obstacles[0].kind == "walker"
    with pytest.raises(ValueError, match="robott"):
        EpisodeConfig.from_dict({"robott": {}})
    with pytest.raises(ValueError, match="unknown"):
        EpisodeConfig.from_dict({"robot": {"lenght": 1.0}})


def test_record_and_bag(tmp_path):
    from orchard_plugins.bagio import read_bag
    log = run_episode(_cfg(time_limit_s=4.0, obstacles=[ObstacleSpec(kind="walker", x=8.0, meet_time=None)]),
                      1, planners=StraightLinePlanners(), record=True)
    assert log.scans and len(log.scans) == pytest.approx(4.0 * 8, abs=2)
    out = log.write_bag(str(tmp_path / "ep.bag"))
    topics, data = read_bag(out)
    for t in ("/odom", "/scan", "/cmd_vel", "/tf", "/tf_static", "/move_base/ImprovedAStarPlanner/plan",
              "/move_base/ImprovedDWAPlanner/local_plan", "/sim/obstacles"):
        assert t in topics, t
    assert len(data["/scan"]) == len(log.scans)
    log2 = run_episode(_cfg(time_limit_s=1.0, plan_name="GlobalPlanner"), 1, planners=StraightLinePlanners(),
                       record=True)
    topics, _ = read_bag(log2.write_bag(str(tmp_path / "ep2.bag")))
    assert "/move_base/GlobalPlanner/plan" in topics
    with pytest.raises(ValueError, match="record"):
        run_episode(_cfg(time_limit_s=1.0), 1, planners=StraightLinePlanners()).write_bag(str(tmp_path / "x.bag"))


def test_failed_plan_to_next_waypoint_stops_then_retries_or_gives_up():
    w = OrchardWorld(OrchardSpec(rows=3, trees_per_row=6))
    y0 = w.alley_y(0)
    route = [(3.0, y0, 0.0), (5.0, y0, float("nan")), (8.0, y0, 0.0)]
    # the waypoint is approached as a goal (not driven through: that would plan the next leg
    # ahead and spend a failure there), so the next leg is planned at the waypoint
    stop = dict(waypoint_through_max_turn=0.0)
    # two failures (retried once per replan_min_interval_s = 1 s), then it plans and arrives
    log = run_episode(_cfg(route=route, **stop), 1, planners=StraightLinePlanners(fail_goal_x=8.0, fail_times=2))
    assert log.outcome == "success"
    waiting = log.mode == "no_plan"
    assert 15 <= waiting.sum() <= 30                      # ~2 s of standing still
    assert np.all(log.cmd[waiting] == 0.0) and log.replans == 0
    # never plannable: "no_plan" after planner_patience_s
    log = run_episode(_cfg(route=route, **stop), 1, planners=StraightLinePlanners(fail_goal_x=8.0, fail_times=10 ** 6))
    assert log.outcome == "no_plan"
    t_wait = log.t[log.mode == "no_plan"]
    assert t_wait[-1] - t_wait[0] == pytest.approx(5.0, abs=0.25)


class NaNPlanners(StraightLinePlanners):
    def compute(self, *a, **kw):
        c = super().compute(*a, **kw)
        c.v, c.w = float("nan"), float("inf")
        return c


def test_bad_values_give_a_safe_outcome():
    # a local planner returning NaN / inf commands: the robot stays stopped, the episode times out
    log = run_episode(_cfg(time_limit_s=3.0), 1, planners=NaNPlanners())
    assert log.outcome == "timeout" and log.distance == 0.0
    # a silent lidar (every beam a dropout): nothing sensed, no crash
    from orchard_plugins.sim import LidarSpec
    log = run_episode(_cfg(lidar=LidarSpec(dropout=1.0)), 1, planners=StraightLinePlanners())
    assert log.outcome == "success"
    # a start off the map: the real planner cannot plan
    log = run_episode(_cfg(route=[(-5.0, -5.0, 0.0), (5.0, 3.0, 0.0)], time_limit_s=20.0), 1,
                      {"ImprovedAStarPlanner": {"preset": "improved"},
                       "ImprovedDWAPlanner": {"preset": "improved"}})
    assert log.outcome == "no_plan"
    with pytest.raises(ValueError, match="radius"):
        run_episode(_cfg(obstacles=[ObstacleSpec(kind="crosser", radius=0.0)]), 1,
                    planners=StraightLinePlanners())


def test_collision_with_a_parked_box_and_a_static_box_object():
    from orchard_plugins.sim import StaticObject
    cfg = _cfg(obstacles=[ObstacleSpec(kind="parked", name="tractor", x=6.5, length=1.5, width=1.2)])
    log = run_episode(cfg, 1, planners=StraightLinePlanners())
    assert log.cause == "collision:obstacle:tractor"
    # front of the robot (0.3 m) at the box's near face 6.5 - 0.75
    assert log.pose_true[-1][0] == pytest.approx(6.5 - 0.75 - 0.3, abs=0.05)
    assert log.collision_speed > 0.2          # the robot drove into it
    w = OrchardWorld(OrchardSpec(rows=3, trees_per_row=6))
    spec = OrchardSpec(rows=3, trees_per_row=6,
                       extra_objects=[StaticObject(x=6.0, y=w.alley_y(0), radius=None, length=0.4, width=0.4,
                                                   yaw=0.7, name="crate")])
    log = run_episode(_cfg(world=spec), 1, planners=StraightLinePlanners())
    assert log.cause == "collision:obstacle:crate"
