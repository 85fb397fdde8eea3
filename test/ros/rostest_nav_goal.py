#!/usr/bin/env python3
"""rostest node of sim_nav.test: a move_base goal is reached, a goal in a trunk is refused."""
import math
import sys
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry


def goal(x, y):
    g = MoveBaseGoal()
    g.target_pose.header.frame_id = "map"
    g.target_pose.header.stamp = rospy.Time.now()
    g.target_pose.pose.position.x = x
    g.target_pose.pose.position.y = y
    g.target_pose.pose.orientation.w = 1.0
    return g


class NavGoal(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("nav_goal_test")
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        if not cls.client.wait_for_server(rospy.Duration(60.0)):
            raise RuntimeError("no move_base action server")
        rospy.wait_for_message("/orchard_sim/ground_truth", Odometry, timeout=60.0)
        rospy.sleep(3.0)  # sim time: the navigation node's sensor subscriptions connect

    def test_1_goal_in_a_trunk_is_refused(self):
        self.client.send_goal(goal(6.0, 3.0))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(30.0)))
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIn("inside an obstacle", self.client.get_goal_status_text())

    def test_2_goal_is_reached(self):
        self.client.send_goal(goal(5.0, 2.0))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(90.0)))
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, self.client.get_goal_status_text())
        truth = rospy.wait_for_message("/orchard_sim/ground_truth", Odometry, timeout=10.0)
        p = truth.pose.pose.position
        self.assertLess(math.hypot(p.x - 5.0, p.y - 2.0), 0.25)


if __name__ == "__main__":
    rostest.rosrun("orchard_plugins", "nav_goal", NavGoal, sys.argv)
