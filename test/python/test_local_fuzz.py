"""Garbage in, defined result out: random (also NaN / inf) poses, velocities, paths, obstacles
and scans never crash the DWA or the tracker, and a non-normal result is a safe stop."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from orchard_plugins import DWA_MODES, ImprovedDWA, Obstacle, ObstacleTracker

wild = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                 st.floats(-5.0, 5.0))


class Grid:
    def __init__(self, costs):
        self.costs, self.resolution, self.origin = costs, 0.05, (-2.0, -2.0)


GRID = np.zeros((80, 80), np.uint8)
GRID[10:14, 30:60] = 254
DWA = {p: ImprovedDWA(preset=p) for p in ("improved", "traditional")}


@settings(max_examples=150, deadline=None)
@given(pose=st.tuples(wild, wild, wild), vel=st.tuples(wild, wild),
       path=st.lists(st.tuples(wild, wild, wild), max_size=12),
       obstacles=st.lists(st.tuples(wild, wild, wild, wild, wild), max_size=4),
       preset=st.sampled_from(["improved", "traditional"]))
def test_dwa_never_crashes_and_stops_safely(pose, vel, path, obstacles, preset):
    obs = [Obstacle(*o) for o in obstacles]
    arr = np.array(path, dtype=float).reshape(-1, 3)
    cmd = DWA[preset].compute(Grid(GRID), pose, vel, arr, obs)
    assert cmd.mode in DWA_MODES
    assert math.isfinite(cmd.v) and math.isfinite(cmd.w)
    if cmd.mode in ("no_valid_command", "stop", "goal_reached"):
        assert (cmd.v, cmd.w) == (0.0, 0.0)
        assert cmd.reason
    else:
        assert abs(cmd.v) <= 0.5 + 1e-9 and abs(cmd.w) <= 1.0 + 1e-9


@settings(max_examples=100, deadline=None)
@given(ranges=st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=400),
       angle_min=wild, inc=wild,
       pose=st.tuples(wild, wild, wild), stamp=wild)
def test_tracker_never_crashes(ranges, angle_min, inc, pose, stamp):
    tracker = ObstacleTracker()
    tracks = tracker.update(np.array(ranges, dtype=np.float32), angle_min, inc, pose, stamp)
    assert tracker.last_result.status in ("ok", "invalid_scan", "invalid_pose", "stale_stamp")
    for t in tracks:
        assert math.isfinite(t.x) and math.isfinite(t.vx)
