"""NavCore's blocked-path test reads a window around the robot, not the whole global costmap
(the distance field of a 200 x 100 m map costs ~170 ms a cycle): the same answer as the whole
map, for objects beside, on and off the checked stretch."""
import numpy as np
import pytest

from orchard_plugins import Costmap, ImprovedAStar
from orchard_plugins.costmaps import _window


@pytest.mark.parametrize("obj", [(9.0, 5.2), (9.0, 5.5), (9.0, 6.0), (14.5, 5.0), (4.0, 5.25)])
def test_window_check_equals_the_whole_map(obj):
    res = 0.05
    grid = np.zeros((int(20 / res), int(60 / res)), dtype=np.uint8)     # 60 x 20 m
    grid[0, :] = grid[-1, :] = 254
    j, i = int(obj[1] / res), int(obj[0] / res)
    grid[j - 2:j + 3, i - 2:i + 3] = 254                                 # a 0.25 m object
    path = np.column_stack([np.linspace(2, 58, 1121), np.full(1121, 5.0), np.zeros(1121)])
    astar = ImprovedAStar()
    pose, distance, skip = (6.0, 5.05), 3.0, 0.7
    whole = astar.check_path(Costmap(grid, res, (0.0, 0.0)), path, pose, distance - skip, skip)
    win, origin = _window(grid, res, (0.0, 0.0), pose, distance + astar.params.path_check_clearance + 1.0)
    assert win.size < grid.size / 10
    part = ImprovedAStar().check_path(Costmap(win, res, origin), path, pose, distance - skip, skip)
    assert part.blocked == whole.blocked


def test_window_off_the_map_is_the_whole_map():
    grid = np.zeros((10, 10), dtype=np.uint8)
    win, origin = _window(grid, 0.1, (0.0, 0.0), (50.0, 50.0), 2.0)
    assert win.shape == grid.shape and origin == (0.0, 0.0)
