"""The independent safety layer (orchard_plugins.safety_layer over the C++ core) and its place
in the simulator's loop: a planner that drives straight at a person is stopped short of them, a
normal alley drive goes through untouched, and a scan that is stale, empty or malformed is a
stop with its reason, never an exception."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from orchard_plugins.bench.scenario import ScenarioError, load_scenario, parse_scenario
from orchard_plugins.bench.sim_adapter import config_of
from orchard_plugins.safety_layer import SAFETY_PARAM_NAMES, SafetyLayer, parse_footprint
from orchard_plugins.sim import EpisodeConfig, LidarSpec, ObstacleSpec, OrchardSpec, OrchardWorld, run_episode
from orchard_plugins.sim.safety import SafetyLayerSpec

import pathlib
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]
BEAMS = 360
INC = 2 * math.pi / BEAMS


def ring(distance_ahead=None):
    """A 360-beam scan (laser at base_link), everything out of range but one return straight
    ahead (beam 180: angle 0) at ``distance_ahead``."""
    r = np.full(BEAMS, np.inf)
    if distance_ahead is not None:
        r[180] = distance_ahead
    return r


# --------------------------------------------------------------------------- the Python class
def test_parameters_by_name_and_their_errors():
    layer = SafetyLayer(stop_margin=0.08, horizon=1.5)
    assert layer.params.stop_margin == 0.08 and layer.params.horizon == 1.5
    assert layer.params.slow_margin == 0.10           # the core's default
    assert set(SAFETY_PARAM_NAMES) >= {"stop_margin", "slow_margin", "horizon", "scan_timeout"}
    with pytest.raises(TypeError, match="unexpected keyword argument 'stop_margn'"):
        SafetyLayer(stop_margn=0.1)
    with pytest.raises(TypeError, match="parameter 'horizon' must be a number, got 'long'"):
        SafetyLayer(horizon="long")
    with pytest.raises(ValueError, match="^SafetyLayer: slow_margin must be >= stop_margin$"):
        SafetyLayer(stop_margin=0.5, slow_margin=0.3)


def test_footprint_in_costmap_2d_format():
    assert parse_footprint("[[0.3, 0.25], [0.3, -0.25], [-0.3, -0.25], [-0.3, 0.25]]")[1] == (0.3, -0.25)
    with pytest.raises(ValueError, match="footprint must be >= 3 finite"):
        parse_footprint("[[0.3, 0.25]]")
    with pytest.raises(ValueError, match="footprint must be a list"):
        parse_footprint("[[0.3, oops")
    # a longer robot (a tool 0.3 m in front): the same return is nearer to it
    long_nose = SafetyLayer(footprint=[[0.6, 0.25], [0.6, -0.25], [-0.3, -0.25], [-0.3, 0.25]])
    assert long_nose.set_scan(ring(1.0), -math.pi, INC, 0.15, 12.0) == ""
    assert long_nose.filter(0.0, 0.0).nearest[2] == pytest.approx(0.4)
    round_robot = SafetyLayer(footprint="[]", robot_radius=0.35)
    round_robot.set_scan(ring(1.0), -math.pi, INC, 0.15, 12.0)
    assert round_robot.filter(0.0, 0.0).nearest[2] == pytest.approx(0.65)


def test_a_return_ahead_cuts_the_command_and_the_mount_moves_it():
    layer = SafetyLayer()
    assert layer.set_scan(ring(0.6), -math.pi, INC, 0.15, 12.0, mount=(0.0, 0.0, 0.0), stamp=0.0) == ""
    r = layer.filter(0.5, 0.0, velocity=(0.0, 0.0), now=0.05)
    assert r.state in ("slow", "stop") and 0.0 <= r.v < 0.5 and r.min_clearance >= 0.05 - 1e-9
    assert r.nearest == pytest.approx((0.6, 0.0, 0.3))
    # the same return seen by a laser turned backwards is behind the robot: forward is free
    layer.set_scan(ring(0.6), -math.pi, INC, 0.15, 12.0, mount=(0.0, 0.0, math.pi), stamp=0.0)
    assert layer.filter(0.5, 0.0, now=0.05).state == "clear"
    assert layer.filter(-0.5, 0.0, now=0.05).state in ("slow", "stop")


@pytest.mark.parametrize("scan, reason", [
    (dict(ranges=[]), "scan invalid: no beams"),
    (dict(ranges=np.full(BEAMS, np.nan)), "scan invalid: 360 of 360 beams NaN"),
    (dict(ranges=["a"] * BEAMS), "scan invalid: not numbers"),
    (dict(angle_increment=float("nan")), "scan invalid: angle_min and angle_increment must be finite"),
    (dict(range_min=5.0, range_max=1.0), "scan invalid: range_min and range_max"),
    (dict(mount=(0.0, 0.0)), "scan invalid: one laser mount, or one per beam"),
    (dict(mount=np.zeros((3, 3))), "scan invalid: one laser mount, or one per beam"),
    (dict(stamp=None), "scan invalid: not numbers"),
])
def test_empty_nan_and_malformed_scans_stop_with_the_reason(scan, reason):
    layer = SafetyLayer()
    good = dict(ranges=ring(3.0), angle_min=-math.pi, angle_increment=INC, range_min=0.15, range_max=12.0,
                mount=(0.0, 0.0, 0.0), stamp=0.0)
    assert layer.set_scan(**good) == ""
    assert layer.filter(0.3, 0.0).state == "clear"
    err = layer.set_scan(**{**good, **scan})
    assert err.startswith(reason)
    r = layer.filter(0.3, 0.0)
    assert (r.v, r.w, r.state) == (0.0, 0.0, "stop") and r.reason.startswith(reason)


def test_a_stale_scan_and_non_numbers_stop():
    layer = SafetyLayer()
    layer.set_scan(ring(), -math.pi, INC, 0.15, 12.0, stamp=10.0)
    assert layer.filter(0.3, 0.2, now=10.45).state == "clear"
    r = layer.filter(0.3, 0.2, now=10.55)
    assert (r.v, r.w, r.state) == (0.0, 0.0, "stop") and r.reason.startswith("scan stale: 0.550 s old")
    assert SafetyLayer().filter(0.3, 0.0).reason == "no scan"
    for bad, reason in ((dict(v="fast"), "command not finite"), (dict(v=float("nan")), "command not finite"),
                        (dict(velocity=None), "current velocity not finite"),
                        (dict(velocity=(0.0, "x")), "current velocity not finite"),
                        (dict(now=None), "time not finite")):
        r = layer.filter(**{**dict(v=0.3, w=0.0, velocity=(0.0, 0.0), now=10.1), **bad})
        assert (r.v, r.w, r.state, r.reason) == (0.0, 0.0, "stop", reason)


def test_turning_in_place_next_to_a_point_and_backing_away():
    layer = SafetyLayer()
    r = np.full(BEAMS, np.inf)
    r[270] = 0.45          # angle +pi/2: 0.20 m beside the left side
    layer.set_scan(r, -math.pi, INC, 0.15, 12.0)
    for w in (0.8, -0.8):
        out = layer.filter(0.0, w)
        assert out.state != "stop" and out.v == 0.0 and out.w * w > 0
    layer.set_scan(ring(0.32), -math.pi, INC, 0.15, 12.0)   # 0.02 m before the bumper
    assert layer.filter(0.3, 0.0).state == "stop"
    back = layer.filter(-0.3, 0.0)
    assert (back.state, back.v) == ("clear", -0.3)


# --------------------------------------------------------------------------- in the loop
class StraightAt:
    """Test double with the DefaultPlanners interface: the straight line to the goal at 0.5 m/s,
    whatever is on it (knows nothing of obstacles)."""

    def __init__(self, speed=0.5):
        self.speed = speed

    def reset(self):
        pass

    def plan(self, costmap, start, goal):
        n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / 0.05))
        yaw = math.atan2(goal[1] - start[1], goal[0] - start[0])
        return np.column_stack([np.linspace(start[0], goal[0], n), np.linspace(start[1], goal[1], n),
                                np.full(n, yaw)])

    def track(self, scan, pose, static_costmap):
        return []

    def tracks_array(self, tracks):
        return np.zeros((0, 5))

    def compute(self, local_costmap, pose, vel, path, tracks):
        i = int(np.argmin(np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])))
        j = min(i + 10, len(path) - 1)
        a = math.atan2(path[j, 1] - pose[1], path[j, 0] - pose[0]) - pose[2]
        a = math.atan2(math.sin(a), math.cos(a))
        return SimpleNamespace(v=self.speed, w=max(-1.0, min(1.0, 2.0 * a)), mode="normal",
                               trajectory=None, compute_ms=0.1, lateral_error=float("nan"))


def _alley(**kw):
    world = OrchardSpec(rows=3, trees_per_row=8)
    y = OrchardWorld(world).alley_y(0)
    base = dict(world=world, route=[(3.0, y, 0.0), (13.0, y, 0.0)], time_limit_s=40.0)
    base.update(kw)
    return EpisodeConfig(**base)


PERSON_STANDING = ObstacleSpec(kind="parked", name="person", x=8.0, radius=0.25)
# walks 1 m toward the robot, then stands on the centre line
PERSON_WALKING = ObstacleSpec(kind="walker", name="person", x=9.0, travel=1.0, speed=0.3, radius=0.25,
                              meet_time=None, start_time=0.0)
# walks away down the alley, pausing every 2 s: the robot catches up with them
PERSON_AHEAD = ObstacleSpec(kind="stop_and_go", name="person", x=5.5, heading=0.0, speed=0.2, radius=0.25,
                            meet_time=None, start_time=0.0, go_time=2.0, stop_time=2.0, travel=3.0)
NO_NOISE = LidarSpec(noise_fraction=0.0, noise_min=0.0, dropout=0.0)


@pytest.mark.parametrize("person", [PERSON_STANDING, PERSON_WALKING, PERSON_AHEAD], ids=["standing", "walking",
                                                                                       "ahead"])
def test_a_planner_driving_straight_at_a_person_is_stopped_short_of_them(person):
    without = run_episode(_alley(obstacles=[person], lidar=NO_NOISE), 1, planners=StraightAt())
    assert without.cause.startswith("collision:obstacle:person") and without.collision_speed > 0.3
    log = run_episode(_alley(obstacles=[person], lidar=NO_NOISE, safety_layer={"enabled": True}), 1,
                      planners=StraightAt())
    assert log.outcome == "timeout"            # never through the person, never into them
    assert np.nanmin(log.min_obstacle_clearance) >= 0.05   # the stop margin, on the true geometry
    s = log.safety_layer
    # held at the margin it flickers between slow and stop from cycle to cycle: one event
    assert s["stop_events"] == 1 and s["stop_cycles"] > 10
    assert np.all(log.cmd[:, 0] <= 0.5 + 1e-12)
    # the robot got close: the layer stopped it at its margin, not far away
    assert np.nanmin(log.min_obstacle_clearance) < 0.15


def test_with_the_lidars_noise_the_margin_holds_to_within_the_noise():
    log = run_episode(_alley(obstacles=[PERSON_STANDING], safety_layer={"enabled": True}), 1,
                      planners=StraightAt())
    assert log.outcome == "timeout"
    # 1 % range noise (>= 5 mm, 1 sigma) on a return about 0.6 m away
    assert np.nanmin(log.min_obstacle_clearance) >= 0.05 - 0.02


def test_a_stricter_stop_margin_from_the_config_keeps_more_room():
    log = run_episode(_alley(obstacles=[PERSON_STANDING], lidar=NO_NOISE,
                             safety_layer={"enabled": True, "stop_margin": 0.25, "slow_margin": 0.4}), 1,
                      planners=StraightAt())
    assert 0.25 <= np.nanmin(log.min_obstacle_clearance) < 0.35


def test_a_stale_scan_in_the_loop_stops_the_robot():
    # one revolution a second: the scan is older than scan_timeout (0.5 s) half the time
    log = run_episode(_alley(lidar=LidarSpec(rate_hz=1.0), safety_layer={"enabled": True}), 1,
                      planners=StraightAt())
    s = log.safety_layer
    stale = sum(n for k, n in s["reasons"].items() if k.startswith("scan stale"))
    assert stale > 0 and s["sensor_stop_cycles"] >= stale
    stopped = np.array([x == "stop" for x in s["state"]])
    assert np.all(log.cmd[:len(stopped)][stopped] == 0.0)


def test_off_by_default_and_the_spec_is_checked():
    assert EpisodeConfig().safety_layer.enabled is False
    assert run_episode(_alley(time_limit_s=3.0), 1, planners=StraightAt()).safety_layer is None
    cfg = EpisodeConfig.from_dict({"safety_layer": {"enabled": True, "stop_margin": 0.1}})
    assert cfg.safety_layer == SafetyLayerSpec(enabled=True, params={"stop_margin": 0.1})
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['stop_margn'\]"):
        EpisodeConfig.from_dict({"safety_layer": {"enabled": True, "stop_margn": 0.1}})
    with pytest.raises(ValueError, match="slow_margin must be >= stop_margin"):
        EpisodeConfig.from_dict({"safety_layer": {"stop_margin": 0.5}})
    with pytest.raises(ValueError, match="enabled must be true or false"):
        EpisodeConfig.from_dict({"safety_layer": {"enabled": "yes"}})


def _s1_with(block):
    data = yaml.safe_load((ROOT / "scenarios" / "s1_straight_alley.yaml").read_text())
    data.setdefault("sim", {})["safety_layer"] = block
    return data


def test_a_scenario_file_sets_it_in_its_sim_section():
    sc = parse_scenario(_s1_with({"enabled": True, "stop_margin": 0.08}), "s1.yaml", geometry=False)
    cfg = config_of(sc, "improved")
    assert cfg.safety_layer.enabled and cfg.safety_layer.params == {"stop_margin": 0.08}
    with pytest.raises(ScenarioError, match=r"s1.yaml: sim(\.safety_layer)?: .*unknown parameter"):
        parse_scenario(_s1_with({"enabled": True, "margin": 0.08}), "s1.yaml", geometry=False)


@pytest.mark.parametrize("name, seed", [("s1_straight_alley", 1000), ("s2_multi_point", 2001)])
def test_a_normal_alley_drive_goes_through_unchanged(name, seed):
    """S1 (the alley's centre, 0.67 m to each trunk line) and S2 (through the gaps between the
    trees) with the improved planners: the same success, the layer never stops the robot."""
    sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    params = sc.configs["improved"].planner_params()
    cfg = config_of(sc, "improved")
    base = run_episode(cfg, seed, params)
    cfg.safety_layer = {"enabled": True}
    log = run_episode(cfg, seed, params)
    assert base.outcome == log.outcome == "success"
    s = log.safety_layer
    assert s["stop_events"] == 0 and s["stop_cycles"] == 0
    # the only stops: the first 0.2 s, before the first revolution is in
    assert s["sensor_stop_cycles"] == s["reasons"].get("no scan", 0) <= 2
    # the 0.2 s at the start shift the run a little (S2's times spread by seconds over seeds)
    assert log.time_to_goal == pytest.approx(base.time_to_goal, rel=0.1)
    if name.startswith("s1"):
        assert s["slow_cycles"] == 0
