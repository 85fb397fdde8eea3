// Small ROS helpers shared by the two move_base adapters: message <-> core type conversion,
// plan transformation with tf2 and plan pruning, parameter loading into the core's Params
// structs. No algorithm lives here: planning, tracking and scoring are in the core.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <costmap_2d/costmap_2d.h>
#include <geometry_msgs/Point.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Quaternion.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>

#include "orchard_plugins/grid.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {
namespace ros_utils {

/// Frame id without a leading '/' (tf2 rejects it, tf1-era configs still carry it).
std::string stripSlash(const std::string& frame);

/// Yaw [rad] of a quaternion (0 for a non-finite or zero quaternion).
double yawOf(const geometry_msgs::Quaternion& q);
/// Quaternion of a planar yaw [rad].
geometry_msgs::Quaternion quaternionOf(double yaw);
/// Planar pose of a PoseStamped (frame ignored).
Pose2D pose2DOf(const geometry_msgs::Pose& p);

/// A read-only view of a costmap's cost array (valid while the costmap is locked and unchanged).
GridView gridViewOf(const costmap_2d::Costmap2D& costmap);

/// Core poses -> nav_msgs/Path (and PoseStamped list) in `frame` at `stamp`.
nav_msgs::Path toPathMsg(const std::vector<Pose2D>& poses, const std::string& frame,
                         const ros::Time& stamp);
std::vector<geometry_msgs::PoseStamped> toPoseStamped(const std::vector<Pose2D>& poses,
                                                      const std::string& frame,
                                                      const ros::Time& stamp);
/// PoseStamped list -> nav_msgs/Path.
nav_msgs::Path toPathMsg(const std::vector<geometry_msgs::PoseStamped>& plan,
                         const std::string& frame, const ros::Time& stamp);

/// Planar (x, y, yaw) of a transform.
Pose2D pose2DOf(const geometry_msgs::Transform& t);
/// Apply the planar part of `t` (x, y, yaw) to a planar pose.
Pose2D applyPlanar(const Pose2D& t, const Pose2D& p);

/// The latest transform `target <- source`; false (and `err`) when tf2 has none within `timeout`.
bool lookupPlanar(const tf2_ros::Buffer& tf, const std::string& target, const std::string& source,
                  const ros::Time& time, const ros::Duration& timeout, Pose2D& out,
                  std::string& err);

/// Plan poses (all in the plan's frame) moved by the planar transform `t` into the target frame,
/// as a row-major n x 3 (x, y, yaw) array, the layout of ImprovedDWA::compute().
std::vector<double> transformPlanXYYaw(const std::vector<geometry_msgs::PoseStamped>& plan,
                                       const Pose2D& t);

/// Index of the plan pose nearest to (x, y), searched from `from` onward (-1 for an empty plan).
int nearestPoseIndex(const std::vector<double>& xyyaw, double x, double y, std::size_t from = 0);

/// Prunes a row-major (x, y, yaw) plan for the local planner: drops the poses before the one
/// nearest to the robot minus `keep_behind` metres of arc length, and everything after the plan
/// first leaves a square of half-size `half_window` [m] around the robot (the local costmap).
std::vector<double> prunePlan(const std::vector<double>& xyyaw, double robot_x, double robot_y,
                              double keep_behind, double half_window);

/// Transform changed enough (translation [m] or rotation [rad]) to re-transform a cached plan.
bool planarChanged(const Pose2D& a, const Pose2D& b, double max_translation, double max_rotation);

/// The cause of a planner result for counting: its reason up to the first digit or '(' (so
/// "no admissible trajectory (41 of 820 samples collide)" counts as "no admissible
/// trajectory"), without trailing blanks and punctuation; "unknown" when empty.
std::string causeKey(const std::string& reason);

/// costmap_2d footprint points -> (x, y) pairs.
std::vector<std::pair<double, double>> polygonOf(const std::vector<geometry_msgs::Point>& footprint);

/// Parameter loading: `value` keeps its (C++ default) value when the parameter is not set.
/// The integer overload accepts any integer type; booleans and doubles are read as such.
template <typename T>
void loadParam(const ros::NodeHandle& nh, const std::string& name, T& value) {
  nh.param(name, value, value);
}
void loadParam(const ros::NodeHandle& nh, const std::string& name, std::int64_t& value);

}  // namespace ros_utils
}  // namespace orchard_plugins
