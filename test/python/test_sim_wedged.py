"""The closed loop from a robot wedged beside a trunk: its side 0.02 m from the trunk, inside the
DWA's footprint padding, as a swerve or a step aside into a tree-row gap can leave it (the
simulated robot, like the real one under the paper's DWA, does not reverse). Every rollout
starts inside the padding; without unwedging (`unwedge_depth: 0`, the traditional preset's
setting) the robot stands there until the time limit, with it it drives out and reaches the
goal without touching the trunk (docs/local_planner.md, "Wedged")."""
import numpy as np
import pytest

from orchard_plugins.sim import EpisodeConfig, OrchardSpec, OrchardWorld, run_episode


def _wedged(gap):
    world = OrchardSpec(rows=3, trees_per_row=8)
    w = OrchardWorld(world)
    y0 = w.alley_y(0)
    trunk_y = y0 + world.row_spacing / 2
    # Level with the trunk at x = tree_x(3), the 0.5 m wide footprint's left side `gap` from it.
    y = trunk_y - (0.25 + world.trunk_diameter / 2 + gap)
    return EpisodeConfig(world=world, route=[(w.tree_x(3), y, 0.0), (w.tree_x(6), y0, 0.0)], time_limit_s=60.0)


def test_a_robot_wedged_beside_a_trunk_drives_out():
    log = run_episode(_wedged(0.02), 1, {"ImprovedAStarPlanner": {}, "ImprovedDWAPlanner": {}})
    assert log.outcome == "success", log.cause
    assert np.nanmin(log.min_trunk_clearance) > 0.0


def test_without_unwedging_it_stands_there():
    log = run_episode(_wedged(0.02), 1, {"ImprovedAStarPlanner": {}, "ImprovedDWAPlanner": {"unwedge_depth": 0.0}})
    assert log.outcome == "timeout", log.cause
    # It never moved toward the trunk either: it stood.
    assert np.ptp(log.pose_true[:, 1]) < 0.02
