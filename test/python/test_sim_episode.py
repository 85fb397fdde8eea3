"""Closed-loop episodes with the project's planners (ImprovedAStar, ImprovedDWA, ObstacleTracker)."""
import math

import numpy as np
import pytest

from orchard_plugins.sim import EpisodeConfig, ObstacleSpec, OrchardSpec, OrchardWorld, StaticObject, run_episode

PRESETS = ("improved", "traditional")


def _alley(length=6.0, **kw):
    spec = OrchardSpec(rows=3, trees_per_row=8)
    w = OrchardWorld(spec)
    y = w.alley_y(0)
    base = dict(world=spec, route=[(3.0, y, 0.0), (3.0 + length, y, 0.0)],
                reference_line=w.alley_centerline(0))
    base.update(kw)
    return EpisodeConfig(**base), w


def _params(preset):
    return {"ImprovedAStarPlanner": {"preset": preset}, "ImprovedDWAPlanner": {"preset": preset}}


@pytest.mark.parametrize("preset", PRESETS)
def test_short_alley_episode_reaches_goal(preset):
    cfg, _ = _alley()
    log = run_episode(cfg, 3, _params(preset))
    assert log.outcome == "success", log.cause
    assert log.time_to_goal < cfg.time_limit()
    assert np.nanmin(log.min_trunk_clearance) > 0.3
    assert np.nanmax(log.lateral_deviation) < 0.2
    assert np.isfinite(log.decision_ms[:-1]).all()
    assert log.global_plans and log.global_plans[0][1].shape[1] == 3
    # the goal check used the estimate, the truth is within the tolerance plus the noise
    assert math.hypot(*(log.pose_true[-1, :2] - log.route[-1, :2])) < 0.3


def test_same_seed_same_log_with_real_planners():
    cfg, _ = _alley(4.0, obstacles=[ObstacleSpec(kind="parked", x=6.0, lateral=0.6, radius=0.15)])
    a = run_episode(cfg, 11, _params("improved"))
    b = run_episode(cfg, 11, _params("improved"))
    for k in ("t", "pose_true", "pose_est", "cmd", "odom_twist", "lateral_deviation", "obstacle_xy"):
        assert np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True), k
    assert list(a.mode) == list(b.mode) and a.cause == b.cause and a.replans == b.replans


def test_unknown_object_on_the_path_is_sensed_and_avoided_or_stopped_for():
    # a 0.2 m object in the alley the map does not know: the robot must not hit it
    cfg, w = _alley(8.0, obstacles=[ObstacleSpec(kind="parked", name="stone", x=7.0, lateral=-0.35,
                                                 radius=0.1)], time_limit_s=25.0)
    log = run_episode(cfg, 5, _params("improved"))
    assert log.cause != "collision:obstacle:stone"
    assert not log.cause.startswith("collision:trunk")


def test_goal_inside_a_trunk_gives_no_plan():
    spec = OrchardSpec(rows=3, trees_per_row=8)
    w = OrchardWorld(spec)
    t = w.trunks[3]
    cfg = EpisodeConfig(world=spec, route=[(3.0, w.alley_y(0), 0.0), (t[0], t[1], 0.0)])
    log = run_episode(cfg, 1, _params("improved"))
    assert log.outcome == "no_plan" and log.cause == "no_plan"


def test_static_unknown_object_in_world_spec_is_not_in_the_map():
    spec = OrchardSpec(rows=3, trees_per_row=8, extra_objects=[StaticObject(x=6.0, y=3.0, radius=0.2)])
    w = OrchardWorld(spec)
    assert not w.occupancy()[int(3.0 / 0.05), int(6.0 / 0.05)]
    cfg = EpisodeConfig(world=spec, route=[(3.0, 3.0, 0.0), (10.0, 3.0, 0.0)], time_limit_s=25.0)
    log = run_episode(cfg, 2, _params("improved"))
    assert log.cause != "collision:obstacle:object0"
    assert np.nanmin(log.min_obstacle_clearance) > 0.0
