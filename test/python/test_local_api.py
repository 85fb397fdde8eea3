"""The Python API of the local planner: names, presets, parameters, result fields, bad input."""
import math
import re
import pathlib

import numpy as np
import pytest

import orchard_plugins as op
from orchard_plugins import ImprovedDWA, Obstacle, ObstacleTracker

ROOT = pathlib.Path(__file__).resolve().parents[2]


class Grid:
    """Any object with .costs/.resolution/.origin is accepted as a local costmap."""

    def __init__(self, costs, resolution=0.05, origin=(0.0, 0.0)):
        self.costs, self.resolution, self.origin = costs, resolution, origin


def free_grid(size_m=4.0, res=0.05, centre=(0.0, 0.0)):
    n = int(round(size_m / res))
    return Grid(np.zeros((n, n), np.uint8), res, (centre[0] - size_m / 2, centre[1] - size_m / 2))


def straight_path(length=10.0, step=0.05, y=0.0):
    xs = np.arange(0.0, length + 1e-9, step)
    return np.column_stack([xs, np.full_like(xs, y), np.zeros_like(xs)])


def header_fields(header, struct):
    """The in-class defaults of `struct` as written; one taken from another struct
    (`KinematicLimits().max_vel_x`) is that struct's."""
    text = (ROOT / "include/orchard_plugins" / header).read_text()
    body = text[text.index(f"struct {struct} {{"):]
    body = body[: body.index("\n};")]
    return {m.group(2): _from_struct(m.group(3)) for m in
            re.finditer(r"^\s+(double|int|bool) (\w+) = ([^;]+);", body, re.M)}


def _from_struct(default):
    m = re.fullmatch(r"(\w+)\(\)\.(\w+)", default)
    if not m:
        return default
    include = ROOT / "include/orchard_plugins"
    header, = [p for p in include.rglob("*.h") if f"struct {m.group(1)} {{" in p.read_text()]
    return header_fields(header.relative_to(include), m.group(1))[m.group(2)]


def test_public_names():
    for name in ("ImprovedDWA", "ObstacleTracker", "Obstacle"):
        assert name in op.__all__
    o = Obstacle(1.0, 2.0, 0.1, -0.2, 0.3)
    assert (o.x, o.y, o.vx, o.vy, o.radius) == (1.0, 2.0, 0.1, -0.2, 0.3)


@pytest.mark.parametrize("header,struct,cls", [
    ("dwa/params.h", "DWAParams", op.DWAParams),
    ("obstacle_tracker.h", "ObstacleTrackerParams", op.ObstacleTrackerParams),
])
def test_every_params_field_is_bound_with_its_cpp_default(header, struct, cls):
    fields = header_fields(header, struct)
    bound = cls()
    assert set(fields) == {n for n in dir(bound) if not n.startswith("_")
                           and not callable(getattr(bound, n))}
    for name, default in fields.items():
        value = getattr(bound, name)
        if default in ("true", "false"):
            assert value is (default == "true"), name
        else:
            assert value == pytest.approx(float(default)), name


def test_paper_defaults():
    p = ImprovedDWA().params
    assert p.conflict_angle == pytest.approx(math.radians(30), abs=1e-4)
    assert p.lookahead == 0.5 and p.replan_lateral_error == 0.3 and p.target_vel_x == 0.3
    assert p.vx_samples >= 15 and p.vth_samples >= 31
    assert (p.footprint_length, p.footprint_width) == (0.6, 0.5)


def test_presets_and_keywords():
    trad = ImprovedDWA(preset="traditional").params
    assert not any(getattr(trad, n) for n in op.DWA_PARAM_NAMES if n.startswith("use_"))
    imp = ImprovedDWA().params
    assert all(getattr(imp, n) for n in op.DWA_PARAM_NAMES if n.startswith("use_"))
    assert ImprovedDWA(preset="traditional", vx_samples=7).params.vx_samples == 7
    with pytest.raises(TypeError):
        ImprovedDWA(no_such_parameter=1)
    with pytest.raises(ValueError):
        ImprovedDWA(preset="fancy")
    with pytest.raises(TypeError):
        ObstacleTracker(no_such_parameter=1)


@pytest.mark.parametrize("params", [
    {"vx_samples": 0}, {"vth_samples": 0}, {"min_vel_x": 0.6}, {"acc_lim_x": -1.0},
    {"sim_time": 0.0}, {"threat_warn_on": 0.9}, {"target_vel_x": 0.8},
    {"max_vel_x": float("nan")},
])
def test_inconsistent_parameters_are_rejected_clearly(params):
    with pytest.raises(ValueError, match="invalid DWA parameters"):
        ImprovedDWA(**params)


def test_compute_result_fields():
    dwa = ImprovedDWA(vx_samples=20, vth_samples=40)
    cmd = dwa.compute(free_grid(), pose=(0.0, 0.0, 0.0), velocity=(0.3, 0.0),
                      global_path=straight_path(), obstacles=[])
    assert cmd.mode == "normal"
    assert 0.25 - 1e-9 <= cmd.v <= 0.3 + 1e-9
    assert cmd.trajectory.shape == (21, 3)
    assert set(cmd.scores) == {"heading", "clearance", "velocity", "path_distance",
                               "path_alignment", "total"}
    assert cmd.compute_ms > 0.0
    assert cmd.lateral_error == pytest.approx(0.0)
    assert cmd.sub_goal[0] == pytest.approx(0.5)
    assert cmd.n_samples == 800
    assert cmd.samples.shape == (0, 20, 3)


def test_publish_samples_returns_every_rollout():
    dwa = ImprovedDWA(vx_samples=5, vth_samples=7, publish_samples=True)
    cmd = dwa.compute(free_grid(), (0.0, 0.0, 0.0), (0.2, 0.0), straight_path())
    assert cmd.samples.shape == (35, 20, 3)
    assert cmd.sample_costs.shape == (35,)
    assert cmd.total_cost == pytest.approx(cmd.sample_costs[cmd.sample_costs >= 0].min())


@pytest.mark.parametrize("pose,velocity,reason", [
    ((float("nan"), 0.0, 0.0), (0.0, 0.0), "pose"),
    ((0.0, float("inf"), 0.0), (0.0, 0.0), "pose"),
    ((0.0, 0.0, 0.0), (float("nan"), 0.0), "velocity"),
])
def test_non_finite_pose_or_velocity_is_a_safe_stop(pose, velocity, reason):
    cmd = ImprovedDWA().compute(free_grid(), pose, velocity, straight_path())
    assert (cmd.v, cmd.w, cmd.mode) == (0.0, 0.0, "no_valid_command")
    assert reason in cmd.reason


def test_empty_or_all_nan_path_is_a_safe_stop():
    dwa = ImprovedDWA()
    for path in (None, np.zeros((0, 3)), np.full((5, 3), np.nan)):
        cmd = dwa.compute(free_grid(), (0.0, 0.0, 0.0), (0.2, 0.1), path)
        assert (cmd.v, cmd.w, cmd.mode) == (0.0, 0.0, "no_valid_command")
        assert "path" in cmd.reason


def test_malformed_arguments_raise_value_error():
    dwa = ImprovedDWA()
    with pytest.raises(ValueError, match="uint8"):
        dwa.compute(Grid(np.zeros((10, 10), np.float32)), (0, 0, 0), (0, 0), straight_path())
    with pytest.raises(ValueError, match="C-contiguous"):
        dwa.compute(Grid(np.zeros((10, 20), np.uint8)[:, ::2]), (0, 0, 0), (0, 0), straight_path())
    with pytest.raises(ValueError, match="shape"):
        dwa.compute(free_grid(), (0, 0, 0), (0, 0), np.zeros((4, 5)))
    with pytest.raises(ValueError, match="Obstacle"):
        dwa.compute(free_grid(), (0, 0, 0), (0, 0), straight_path(), obstacles=[(1, 2)])
    with pytest.raises(ValueError, match="pose"):
        dwa.compute(free_grid(), (0, 0), (0, 0), straight_path())
    with pytest.raises(ValueError, match="costmap"):
        dwa.compute(object(), (0, 0, 0), (0, 0), straight_path())


def test_empty_costmap_is_a_safe_stop():
    cmd = ImprovedDWA().compute(Grid(np.zeros((0, 0), np.uint8)), (0, 0, 0), (0, 0),
                                straight_path())
    assert cmd.mode == "no_valid_command" and "costmap" in cmd.reason


def test_accepts_the_global_planners_costmap():
    costmap = op.Costmap(np.zeros((80, 80), np.uint8), 0.05, (-2.0, -2.0))
    cmd = ImprovedDWA().compute(costmap, (0.0, 0.0, 0.0), (0.2, 0.0), straight_path())
    assert cmd.mode == "normal" and cmd.v > 0.0
    tracker = ObstacleTracker()
    assert tracker.update(np.full(360, np.inf, np.float32), -math.pi, math.radians(1.0),
                          (0.0, 0.0, 0.0), 0.0, costmap) == []
    assert tracker.last_result.status == "ok"


@pytest.mark.parametrize("bad", [
    dict(vx=math.nan), dict(vy=math.inf), dict(radius=math.nan), dict(radius=math.inf),
    dict(radius=-0.3)])
def test_malformed_obstacle_in_the_way_is_taken_as_a_static_disc_and_reported(bad):
    # A finite position with a NaN / infinite velocity or a bad radius is something there that
    # could not be measured: dropped silently, it would be driven into, so it is taken as a
    # static disc of the largest plausible radius (0.8 m).
    dwa = dict(use_lateral_braking=False)
    grid, path = free_grid(), straight_path()
    fields = dict(x=1.7, y=0.0, vx=0.0, vy=0.0, radius=0.2)
    fields.update(bad)
    malformed = Obstacle(fields["x"], fields["y"], fields["vx"], fields["vy"], fields["radius"])
    free = ImprovedDWA(**dwa).compute(grid, (0, 0, 0), (0.3, 0.0), path)
    static = ImprovedDWA(**dwa).compute(grid, (0, 0, 0), (0.3, 0.0), path,
                                        [Obstacle(1.7, 0.0, 0.0, 0.0, 0.8)])
    r = ImprovedDWA(**dwa).compute(grid, (0, 0, 0), (0.3, 0.0), path, [malformed])
    assert static.v < free.v
    assert (r.v, r.w) == (static.v, static.w)
    assert "1 malformed obstacle (non-finite velocity or bad radius) taken as static" in r.reason


def test_obstacle_without_a_finite_position_is_dropped_and_reported():
    r = ImprovedDWA().compute(free_grid(), (0, 0, 0), (0.3, 0.0), straight_path(),
                              [Obstacle(math.nan, 0.0, 0.0, 0.0, 0.2)])
    assert r.mode == "normal" and "1 obstacle without a finite position dropped" in r.reason
