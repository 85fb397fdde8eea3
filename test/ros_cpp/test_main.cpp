// gtest main of the plugin tests: a ROS node (rostest provides the master) with a spinner, so
// that dynamic_reconfigure services and subscriptions are served while the tests run.
#include <gtest/gtest.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "orchard_plugins_ros_gtest");
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
