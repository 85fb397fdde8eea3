"""The standalone navigation stack without ROS (nav_core.NavCore) and the simulator node's
state (sim_node.SimCore): goal checks, parameter plumbing, a closed loop to a goal."""
import math
import pathlib

import numpy as np
import pytest
import yaml

from orchard_plugins.global_planner import PlanningError
from orchard_plugins.ros.nav_core import (NavCore, NavParams, costmap_spec_from_params,
                                          footprint_half_sizes, split_planner_params)
from orchard_plugins.ros.sim_node import SimCore, _compose, _inverse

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


def test_planner_params_split_drops_adapter_keys_and_rejects_unknown():
    ap, a, dp, d, t = split_planner_params(cfg("improved_astar.yaml", "ImprovedAStarPlanner"),
                                           cfg("improved_dwa.yaml", "ImprovedDWAPlanner"))
    assert ap == dp == "improved"
    assert "publish_clearance" not in a and "odom_topic" not in d and "tracker" not in d
    assert t["birth_hits"] == 3
    with pytest.raises(TypeError):
        NavCore(np.zeros((20, 20), np.uint8), 0.05, (0, 0),
                costmap_spec_from_params({}, {}), (0.3, 0.25), {"no_such": 1}, {})


def test_nav_params_validate():
    NavParams().validate()
    for bad in ({"sensor_timeout": 0.0}, {"controller_frequency": float("nan")}, {"max_replans": -1}):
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


def test_sim_core_map_to_odom_and_bad_params():
    sim = SimCore({**WORLD, "noise": False})
    sim.command(0.3, 0.2)
    for _ in range(100):
        sim.step()
    m2o = sim.map_to_odom()
    est = _compose(m2o, tuple(sim.robot.odom))
    assert np.allclose(est[:2], sim.estimate[:2]) and math.isclose(est[2], sim.estimate[2], abs_tol=1e-9)
    assert np.allclose(_compose(m2o, _inverse(m2o)), (0, 0, 0), atol=1e-12)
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
