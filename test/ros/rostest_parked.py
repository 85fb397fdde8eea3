#!/usr/bin/env python3
"""rostest node of sim_parked.test: a goal beyond a parked object is reached with no collision;
with ~expect "pass" the robot never left the alley, with "reroute" it drove through another
alley (its centre more than half a row spacing from the alley's centre line)."""
import math
import sys
import threading
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry
from std_msgs.msg import UInt32


class Parked(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("parked_test")
        cls.expect = rospy.get_param("~expect")
        cls.goal = (float(rospy.get_param("~goal_x")), float(rospy.get_param("~goal_y")))
        cls.alley_y = float(rospy.get_param("~alley_y"))
        cls.half = 0.5 * float(rospy.get_param("~row_spacing"))
        cls.lock = threading.Lock()
        cls.max_off = 0.0      # [m] largest |y - alley centre| of the true pose
        cls.collisions = 0
        rospy.Subscriber("/orchard_sim/ground_truth", Odometry, cls._on_truth)
        rospy.Subscriber("/orchard_sim/collisions", UInt32, cls._on_coll)
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        if not cls.client.wait_for_server(rospy.Duration(60.0)):
            raise RuntimeError("no move_base action server")
        rospy.wait_for_message("/orchard_sim/ground_truth", Odometry, timeout=60.0)
        rospy.sleep(3.0)  # sim time: the navigation node's sensor subscriptions connect

    @classmethod
    def _on_truth(cls, msg):
        with cls.lock:
            cls.last = msg.pose.pose.position
            cls.max_off = max(cls.max_off, abs(msg.pose.pose.position.y - cls.alley_y))

    @classmethod
    def _on_coll(cls, msg):
        with cls.lock:
            cls.collisions = int(msg.data)

    def test_goal_beyond_the_parked_object(self):
        g = MoveBaseGoal()
        g.target_pose.header.frame_id = "map"
        g.target_pose.header.stamp = rospy.Time.now()
        g.target_pose.pose.position.x, g.target_pose.pose.position.y = self.goal
        g.target_pose.pose.orientation.w = 1.0
        self.client.send_goal(g)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(150.0)), "goal not finished in 150 s")
        text = self.client.get_goal_status_text()
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, text)
        with self.lock:
            p, off, coll = self.last, self.max_off, self.collisions
        self.assertLess(math.hypot(p.x - self.goal[0], p.y - self.goal[1]), 0.25)
        self.assertEqual(coll, 0, "collisions with the parked object or a trunk")
        if self.expect == "pass":
            self.assertLess(off, self.half, f"left the alley ({off:.2f} m off its centre line): {text}")
        else:
            self.assertGreater(off, self.half, f"stayed in the blocked alley ({off:.2f} m): {text}")


if __name__ == "__main__":
    rostest.rosrun("orchard_plugins", "parked", Parked, sys.argv)
