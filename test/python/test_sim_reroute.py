"""The closed loop with the project's planners and an object the map does not have: where the
robot does not fit past it, the path is blocked as soon as the object is seen (the global
planner's own clearance test) and the robot goes round through another alley instead of
waiting behind it; where it fits (0.05 m or more to every surface), it passes in the alley. A
standing object next to the path is not a lateral threat that holds the robot in a stop."""
import numpy as np
import pytest

from orchard_plugins.sim import EpisodeConfig, ObstacleSpec, OrchardSpec, OrchardWorld, run_episode

IMPROVED = {"ImprovedAStarPlanner": {}, "ImprovedDWAPlanner": {}}


def _cfg(obstacle):
    world = OrchardSpec(rows=3, trees_per_row=8)
    y = OrchardWorld(world).alley_y(0)
    return EpisodeConfig(world=world, route=[(3.0, y, 0.0), (13.0, y, 0.0)], obstacles=[obstacle]), y


def _nominal(cfg):
    return 10.0 / cfg.nominal_speed


def test_object_that_leaves_no_room_is_rerouted_through_another_alley():
    # A 1.5 m x 1.2 m box in the middle of alley 0: 0.33 m to each tree row, the 0.5 m robot
    # cannot pass. The first plan (made before the robot sees it) runs through it.
    cfg, y = _cfg(ObstacleSpec(kind="parked", name="tractor", x=8.0, lateral=0.0, length=1.5, width=1.2))
    log = run_episode(cfg, 11, IMPROVED)
    assert log.outcome == "success", log.cause
    assert log.replans >= 1
    # Some plan leaves the alley (through the gaps into the next one) ...
    assert max(np.abs(p[:, 1] - y).max() for _, p in log.global_plans) > 1.2
    # ... soon after the robot first saw the box (2.5 m obstacle range): no waiting behind it.
    t_detour = min(t for t, p in log.global_plans if np.abs(p[:, 1] - y).max() > 1.2)
    assert t_detour < 25.0
    assert log.time_to_goal < 2.0 * _nominal(cfg)
    assert np.nanmin(log.min_trunk_clearance) > 0.0


def test_object_the_robot_fits_past_is_passed_in_the_alley():
    # A 0.3 m disc 0.35 m right of the centre line: the left side leaves about 1 m.
    cfg, y = _cfg(ObstacleSpec(kind="parked", name="bin", x=8.0, lateral=-0.35, radius=0.15))
    log = run_episode(cfg, 12, IMPROVED)
    assert log.outcome == "success", log.cause
    # Every plan stays in the alley, and the robot passes the bin on its free (left) side.
    assert max(np.abs(p[:, 1] - y).max() for _, p in log.global_plans) < 0.8
    near = np.abs(log.pose_true[:, 0] - 8.0) < 0.2
    assert (log.pose_true[near, 1] > y - 0.05).all()
    assert np.nanmin(log.min_obstacle_clearance) >= 0.05
    # No lasting emergency stop for a standing object (its track's velocity noise once held
    # the robot in eq. 10's stop for minutes), and no waiting: near the nominal time.
    assert np.count_nonzero(log.mode == "stop") < 20
    assert log.time_to_goal < 1.3 * _nominal(cfg)
