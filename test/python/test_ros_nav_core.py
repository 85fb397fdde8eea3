"""The standalone navigation stack without ROS (nav_core.NavCore) and the simulator node's
state (sim_node.SimCore): goal checks, parameter plumbing, a closed loop to a goal."""
import math
import pathlib

import numpy as np
import pytest
import yaml

from orchard_plugins.global_planner import PlanningError
from orchard_plugins.ros.nav_core import NavCore, NavParams, costmap_spec_from_params, footprint_half_sizes
from orchard_plugins.ros.sim_node import SimCore
from orchard_plugins.se2 import compose, invert, wrap_angle

ROOT = pathlib.Path(__file__).resolve().parents[2]
WORLD = yaml.safe_load((ROOT / "config" / "sim_orchard_40x20.yaml").read_text())


def cfg(name, key=None):
    d = yaml.safe_load((ROOT / "config" / name).read_text())
    return d[key] if key else d


@pytest.fixture(scope="module")
def sim_and_nav():
    sim = SimCore({**WORLD, "noise": False})
    w = sim.world
    nav = NavCore(w.static_costs(), w.resolution, (0.0, 0.0),
                  costmap_spec_from_params(cfg("costmap.yaml"),
                                           cfg("local_costmap.yaml", "local_costmap")),
                  footprint_half_sizes(cfg("costmap.yaml")["footprint"]),
                  cfg("improved_astar.yaml", "ImprovedAStarPlanner"),
                  cfg("improved_dwa.yaml", "ImprovedDWAPlanner"))
    return sim, nav


def test_costmap_spec_follows_the_costmap_yaml():
    spec = costmap_spec_from_params(cfg("costmap.yaml"), cfg("local_costmap.yaml", "local_costmap"))
    assert (spec.resolution, spec.local_width, spec.local_height) == (0.05, 5.0, 5.0)
    assert (spec.obstacle_range, spec.raytrace_range, spec.inf_is_valid) == (5.0, 6.0, True)
    assert (spec.inflation_radius, spec.cost_scaling_factor) == (0.55, 10.0)


def test_footprint_half_sizes():
    assert footprint_half_sizes(cfg("costmap.yaml")["footprint"]) == (0.30, 0.25)
    for bad in ([[0, 0], [1, 1]], [[0, 0], [1, 1], [float("nan"), 0]], "square"):
        with pytest.raises(ValueError):
            footprint_half_sizes(bad)


def test_unknown_planner_parameters_are_rejected():
    # the split itself (adapter keys dropped, the tracker's section): test_config_shape.py
    with pytest.raises(TypeError):
        NavCore(np.zeros((20, 20), np.uint8), 0.05, (0, 0),
                costmap_spec_from_params({}, {}), (0.3, 0.25), {"no_such": 1}, {})


def test_nav_params_validate():
    NavParams().validate()
    p = NavParams(max_planning_retries=-1.0, max_replans=3.0)
    p.validate()
    assert (p.max_planning_retries, p.max_replans) == (-1, 3)
    for bad in ({"sensor_timeout": 0.0}, {"controller_frequency": float("nan")}, {"max_replans": -1},
                {"planner_frequency": -1.0}, {"planner_frequency": float("inf")},
                {"max_planning_retries": -2}, {"max_planning_retries": 1.5}):
        with pytest.raises(ValueError):
            NavParams(**bad).validate()


@pytest.mark.parametrize("goal,ok,words", [
    ((7.0, 2.0, 0.0), True, ""),
    ((4.0, 3.0, 0.0), False, "inside an obstacle"),
    ((4.2, 3.0, 0.0), False, "inscribed radius"),
    ((55.0, 2.0, 0.0), False, "outside the map"),
    ((float("nan"), 2.0, 0.0), False, "not finite"),
])
def test_goal_check(sim_and_nav, goal, ok, words):
    _, nav = sim_and_nav
    check = nav.check_goal(goal)
    assert check.ok is ok and words in check.reason


def test_plan_into_a_trunk_raises_with_the_core_status(sim_and_nav):
    sim, nav = sim_and_nav
    with pytest.raises(PlanningError) as e:
        nav.plan(tuple(sim.estimate), (4.0, 3.0, 0.0))
    assert e.value.status == "goal_occupied"


def test_closed_loop_reaches_a_goal_and_blocked_check(sim_and_nav):
    sim, nav = sim_and_nav
    goal = (6.0, 2.0, 0.0)
    nav.plan(tuple(sim.estimate), goal)
    assert not nav.path_blocked(tuple(sim.estimate), 3.0)
    mode = ""
    for _ in range(400):  # 40 s at 10 Hz
        for _ in range(5):
            scan = sim.step()
            if scan is not None:
                nav.add_scan(scan.ranges, scan.angle_min, scan.angle_increment, tuple(sim.estimate),
                             scan.stamp, scan.range_min)
        cmd = nav.control(tuple(sim.estimate), (sim.robot.enc_v, sim.robot.enc_w))
        mode = str(getattr(cmd.mode, "name", cmd.mode))
        if mode == "goal_reached":
            break
        sim.command(cmd.v, cmd.w)
    assert mode == "goal_reached"
    assert math.hypot(sim.robot.pose[0] - 6.0, sim.robot.pose[1] - 2.0) < 0.25
    assert sim.collisions == 0
    # an obstacle the map does not have, marked on the path ahead, blocks it
    nav.plan(tuple(sim.estimate), (12.0, 2.0, 0.0))
    cm = nav.costmaps
    cm.obstacle[int(2.0 / cm.res), int(8.0 / cm.res)] = 254
    assert nav.path_blocked(tuple(sim.estimate), 3.0)
    cm.reset_obstacles()


def test_blocked_check_does_not_step_over_a_one_cell_wall(sim_and_nav):
    # A plan from x = 1.00 resampled every cell has its poses on cell borders (8.20 / 0.05 is
    # 163.999...): a one-cell line of lethal cells (the face of an object the laser sees) lies
    # between two poses. It blocks, and so does an obstacle beside the path within the inscribed
    # radius; one farther than that does not.
    sim, nav = sim_and_nav
    start = (5.20, 2.0, 0.0)
    nav.plan(start, (12.0, 2.0, 0.0))
    cm = nav.costmaps
    assert not nav.path_blocked(start, 3.0)
    for y0, y1, blocked in ((1.4, 2.6, True), (2.2, 2.6, True), (2.35, 2.6, False)):
        cm.obstacle[int(round(y0 / cm.res)):int(round(y1 / cm.res)), 164] = 254  # x in [8.20, 8.25)
        assert nav.path_blocked(start, 3.0) is blocked, (y0, y1)
        assert not nav.path_blocked(start, 2.5)  # beyond the checked distance
        cm.reset_obstacles()
    # the robot's own cells (under its footprint) do not count
    cm.obstacle[40, int(5.25 / cm.res)] = 254
    assert not nav.path_blocked(start, 3.0)
    cm.reset_obstacles()


def test_sim_core_map_to_odom_and_bad_params():
    sim = SimCore({**WORLD, "noise": False})
    sim.command(0.3, 0.2)
    for _ in range(100):
        sim.step()
    m2o = np.array(sim.map_to_odom())
    est = compose(m2o, np.array(sim.robot.odom))
    assert np.allclose(est[:2], sim.estimate[:2])
    assert math.isclose(wrap_angle(est[2]), sim.estimate[2], abs_tol=1e-9)
    assert np.allclose(compose(m2o, invert(m2o)), (0, 0, 0), atol=1e-12)
    for bad in ({"start": [1.0, float("inf"), 0.0]}, {"physics_rate": 0.0}, {"world": {"rows": 1}},
                {"robot": {"no_such": 1}}):
        with pytest.raises(ValueError):
            SimCore({**WORLD, **bad})


def test_sim_core_counts_a_collision():
    sim = SimCore({**WORLD, "noise": False, "start": [3.3, 3.0, 0.0]})  # nose 0.3 m from a trunk
    sim.command(0.3, 0.0)
    for _ in range(150):
        sim.step()
    assert sim.collisions == 1 and sim.min_clearance <= 0.0


def test_sim_core_min_clearance_to_trunks_and_to_objects():
    # Start (1, 2) facing +x, 0.6 x 0.5 m footprint: the nearest trunk (2, 1) is 0.68 m ahead of
    # the nose and 0.75 m beside it; a parked box 1 m ahead of the nose is the nearest object.
    world = {**WORLD["world"], "extra_objects": [
        {"name": "box", "x": 2.8, "y": 2.0, "length": 0.4, "width": 0.4, "known": False}]}
    sim = SimCore({**WORLD, "world": world, "noise": False, "start": [1.0, 2.0, 0.0]})
    sim.step()
    trunk = math.hypot(2.0 - 1.3, 1.0 - 1.75) - 0.075  # nose corner (1.3, 1.75) to trunk (2, 1)
    assert sim.min_trunk_clearance == pytest.approx(trunk, abs=1e-6)
    assert sim.min_object_clearance == pytest.approx(2.6 - 1.3, abs=1e-6)
    assert sim.min_clearance == pytest.approx(min(trunk, 1.3), abs=1e-6)


def _disc_scan(sensor, centre, radius, n=360):
    """Ranges (n beams over 360 degrees from angle 0) of a laser at ``sensor`` (x, y) seeing one
    disc; inf elsewhere."""
    ang = np.arange(n) * 2 * math.pi / n
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    rel = np.asarray(centre, float) - np.asarray(sensor, float)
    b = d @ rel
    disc = b * b - (rel @ rel - radius * radius)
    r = np.where((disc >= 0) & (b > 0), b - np.sqrt(np.maximum(disc, 0)), np.inf)
    return r.astype(np.float32), 2 * math.pi / n


@pytest.mark.parametrize("dwa,layer,far_half_lethal", [
    ({}, None, True),                                 # the improved planners: on
    ({"preset": "traditional"}, None, False),         # the paper's baseline: off
    ({}, False, False),                               # switched off by parameter
])
def test_standing_track_marks_the_far_half_the_lidar_cannot_see(dwa, layer, far_half_lethal):
    """A bin 2 m ahead: its scans mark its near face only; with the track layer on, the track's
    whole disc is lethal in the costmaps once the tracker has it, far half included."""
    common = {} if layer is None else {"standing_track_layer": layer}
    nav = NavCore(np.zeros((200, 200), np.uint8), 0.05, (0.0, 0.0), costmap_spec_from_params(common, {}),
                  (0.3, 0.25), {}, dwa)
    ranges, inc = _disc_scan((3.0, 5.0), (5.0, 5.0), 0.2)
    for k in range(15):   # 1.4 s: older than moving_min_age (a younger track stands by default)
        nav.add_scan(ranges, 0.0, inc, (3.0, 5.0, 0.0), 0.1 * k)
    assert len(nav.tracks) == 1 and nav.tracks[0].standing
    m = nav.costmaps.master()
    assert m[100, 96] == 254                                    # the near face (x = 4.8): a hit
    assert (m[100, 102] == 254) == far_half_lethal              # the far half (x = 5.125): none
    with pytest.raises(ValueError, match="standing_track_layer"):
        costmap_spec_from_params({"standing_track_layer": "yes"}, {})
