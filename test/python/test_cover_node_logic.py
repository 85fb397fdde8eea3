"""The cover node's goals and tool command from a route.json (no ROS needed)."""
import json

import numpy as np

from orchard_plugins.cli import main
from orchard_plugins.ros.cover_node import pass_goals, tool_on
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld


def test_goals_per_pass_and_tool_on_exactly_over_the_active_span(tmp_path):
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=6), np.random.default_rng(0))
    _, yml = world.write_map(str(tmp_path))
    assert main(["cover", yml, "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    route = json.loads((tmp_path / "o" / "route.json").read_text())
    goals = pass_goals(route)
    assert len(goals) == len(route["passes"]) == 4
    for g, p in zip(goals, route["passes"]):
        assert np.allclose(g["entry"][:2], p["entry"], atol=1e-3) and np.allclose(g["exit"][:2], p["exit"], atol=1e-3)
        x0, x1 = world.tree_x(0), world.tree_x(5)
        y = g["entry"][1]
        assert tool_on(g, 0.5 * (x0 + x1), y)
        assert not tool_on(g, x0 - 0.5, y) and not tool_on(g, x1 + 0.5, y)     # run-in, run-out


def test_a_refused_goal_is_logged_with_the_servers_reason():
    """A pass that fails says why (the server's status text), not only "blocked"."""
    import pytest
    pytest.importorskip("actionlib_msgs")
    from actionlib_msgs.msg import GoalStatus
    from orchard_plugins.ros.cover_node import CoverNode

    class Client:
        def send_goal(self, goal, feedback_cb=None):
            self.goal = goal

        def wait_for_result(self, timeout):
            return True

        def get_state(self):
            return GoalStatus.ABORTED

        def get_goal_status_text(self):
            return "goal (2.00, 3.00) is inside an obstacle (cost 254): rejected"

    class Rospy:
        warnings = []

        class Duration:
            def __init__(self, s):
                self.s = s

        class Time:
            @staticmethod
            def now():
                return 0

        def logwarn(self, fmt, *args):
            self.warnings.append(fmt % args)

    node = object.__new__(CoverNode)
    node.rospy, node.client, node.goal_timeout, node.frame = Rospy(), Client(), 0.0, "map"
    node.tool_state, node.tool_pub = False, None
    node._pose_stamped = lambda pose: pose
    assert node._drive((2.0, 3.0, 0.0)) is False
    assert any("inside an obstacle" in w and "(2.00, 3.00)" in w for w in Rospy.warnings), Rospy.warnings
