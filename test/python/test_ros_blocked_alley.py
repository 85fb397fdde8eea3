"""A parked tractor (not in the map) blocks the alley of the first plan: the standalone
navigation node re-plans around it through the inter-tree gaps and reaches the goal."""
import math

import pytest

from test_ros_nav_sim import Launch, Robot

pytestmark = [pytest.mark.ros, pytest.mark.slow]


BLOCKED = """
world:
  rows: 10
  trees_per_row: 19
  headland_x: 2.0
  headland_y: 1.0
  extra_objects:   # a parked tractor across alley 0, not in the map
    - {name: tractor, x: 9.0, y: 2.0, length: 1.5, width: 1.2, known: false}
start: [1.0, 2.0, 0.0]
"""


def test_blocked_alley_makes_it_replan(roscore, rospy_node, tmp_path):
    world = tmp_path / "blocked.yaml"
    world.write_text(BLOCKED)
    # Slower than the other end-to-end tests: a loaded machine can starve the navigation node's
    # 10 Hz loop while the simulator keeps its pace.
    launch = Launch(tmp_path, f"world_file:={world}", rtf=1.5)
    robot = None
    try:
        robot = Robot(rospy_node, launch)
        robot.goal(14.0, 2.0)
        state, text, GoalStatus = robot.wait(90.0)
        assert state == GoalStatus.SUCCEEDED, "goal state %d: %s\n%s" % (state, text, launch.tail())
        # Either the first plan already leaves the alley (the tracker holds the tractor's face
        # standing from about 7 m and the costmaps have its disc: standing_track_layer) or
        # the blocked check re-routes. The tractor's near face (x = 8.25) is one line of cells
        # in the obstacle layer; the blocked check sees it blocked_check_distance (3 m) ahead,
        # not once the robot is at its bumper (a plan whose poses straddle that line used to
        # miss it: the robot then stopped 0.5 m from the tractor with no valid command).
        blocked = int(text.split("blocked: ")[1].split(",")[0])
        first_leaves = robot.first_plan_max_offset > 1.0
        assert first_leaves or (blocked >= 1 and robot.plans >= 2 and robot.plan_poses[1][0] < 6.5), \
            (robot.first_plan_max_offset, robot.plan_poses, text)
        assert robot.first_plan_max_offset > 1.0 or max(robot.plan_max_offsets) > 1.0, robot.plan_max_offsets
        assert robot.collisions == 0
        x, y = robot.pose()
        assert math.hypot(x - 14.0, y - 2.0) < 0.25
    finally:
        if robot is not None:
            robot.close()
        launch.stop()
