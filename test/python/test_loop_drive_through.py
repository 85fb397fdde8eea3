"""Intermediate waypoints are driven through without stopping where the turn allows it (sim.loop)."""
import math

import numpy as np
import pytest

from orchard_plugins.bench.metrics import count_stops
from orchard_plugins.sim.episode import EpisodeConfig
from orchard_plugins.sim.loop import _drive_through, run_episode
from orchard_plugins.sim.world import OrchardSpec

NAN = math.nan
S2_ROUTE = [(4.0, 3.0, 0.0), (11.0, 3.0, NAN), (13.0, 5.0, NAN), (19.0, 5.0, NAN), (21.0, 7.0, 0.0)]


def _stops(log):
    """The benchmark's stop count (commanded standstills of >= 0.3 s followed by motion)."""
    return count_stops(log.t, log.cmd[:, 0])


def test_drive_through_rule():
    r = np.array(S2_ROUTE)
    assert [_drive_through(r, i, 1.75) for i in range(5)] == [False, True, True, True, False]
    assert not any(_drive_through(r, i, 0.0) for i in range(5))          # 0: never
    assert not _drive_through(r, 1, math.radians(40))                     # the 45 deg turns
    u_turn = np.array([(0.0, 0.0, 0.0), (5.0, 0.0, NAN), (0.0, 0.1, 0.0)])
    assert not _drive_through(u_turn, 1, 1.75)


def test_default_drives_through_gentle_joints_only():
    # 0.35 rad: a weeding pass's nearly straight joints, not S2's 45 deg turns in the gaps
    # (rounding those cost 0.2 m of trunk clearance, docs/simulator.md)
    r = np.array(S2_ROUTE)
    limit = EpisodeConfig(world=OrchardSpec(), route=S2_ROUTE).waypoint_through_max_turn
    assert not any(_drive_through(r, i, limit) for i in range(5))
    straight = np.array([(0.0, 0.0, 0.0), (5.0, 0.05, NAN), (10.0, 0.0, 0.0)])
    assert _drive_through(straight, 1, limit)


@pytest.mark.slow
def test_s2_route_without_stops_and_on_the_path():
    base = dict(world=OrchardSpec(rows=4, trees_per_row=14), route=S2_ROUTE)
    old = run_episode(EpisodeConfig(**base, waypoint_through_max_turn=0.0), 2000)
    new = run_episode(EpisodeConfig(**base, waypoint_through_max_turn=1.75), 2000)
    assert old.outcome == new.outcome == "success"
    assert _stops(old) >= 2                 # it brakes to a standstill at the waypoints
    assert _stops(new) == 0
    assert new.time_to_goal < old.time_to_goal
    assert np.nanmean(new.path_distance) <= 0.03
    assert np.nanmin(new.min_trunk_clearance) > 0.0



@pytest.mark.slow
def test_a_waypoint_under_an_object_is_reached_where_the_planner_moved_it():
    """A cover pass's waypoint (14, 9) that a box not in the map covers is moved by the global
    planner to the nearest free cell (default_tolerance); the robot reaches that cell and drives
    on. Before, the loop waited for the waypoint itself, 0.1 m from the box, and planned the leg
    on from there, back past the box: the robot crept at (13.5, 9.0) until the time limit (the
    cover job's seed 3, where two rows lost 58 and 100 % of their strips)."""
    from orchard_plugins.sim.obstacles import ObstacleSpec
    objs = [ObstacleSpec(kind="parked", name="bin", alley=3, x=8.31, lateral=-0.07, radius=0.152, meet_time=None),
            ObstacleSpec(kind="parked", name="box", alley=3, x=14.12, lateral=-0.23, radius=0.179, meet_time=None)]
    cfg = EpisodeConfig(world=OrchardSpec(rows=6, trees_per_row=14), obstacles=objs,
                        route=[(4.0, 9.0, 0.0), (10.0, 9.0, NAN), (14.0, 9.0, NAN), (18.0, 9.0, NAN), (22.0, 9.0, 0.0)],
                        goal_xy_tolerance=0.05, waypoint_through_max_turn=0.35, time_limit_s=150.0)
    log = run_episode(cfg, 3, {"ImprovedAStarPlanner": {"default_tolerance": 0.6, "keep_side": -1},
                               "ImprovedDWAPlanner": {"xy_goal_tolerance": 0.05}})
    assert log.outcome == "success", (log.cause, log.pose_true[-1])
    assert np.nanmin(log.min_obstacle_clearance) > 0.0
