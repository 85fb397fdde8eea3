// Shared fixtures of the plugin gtests: a tf2 buffer fed by hand and a Costmap2DROS without
// layers whose cost cells the test writes (a small orchard: 0.15 m trunks on a 2 m lattice).
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include <algorithm>
#include <sstream>
#include <type_traits>

#include <costmap_2d/cost_values.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <costmap_2d/costmap_2d_ros.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/buffer.h>

namespace orchard_test {

inline geometry_msgs::Quaternion yawQuat(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

inline geometry_msgs::PoseStamped poseStamped(const std::string& frame, double x, double y,
                                              double yaw = 0.0) {
  geometry_msgs::PoseStamped p;
  p.header.frame_id = frame;
  p.header.stamp = ros::Time::now();
  p.pose.position.x = x;
  p.pose.position.y = y;
  p.pose.orientation = yawQuat(yaw);
  return p;
}

/// `parent -> child` into `tf` (stamped now, or static).
inline void setTransform(tf2_ros::Buffer& tf, const std::string& parent, const std::string& child,
                         double x, double y, double yaw, bool is_static) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = parent;
  t.header.stamp = ros::Time::now();
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.rotation = yawQuat(yaw);
  tf.setTransform(t, "orchard_test", is_static);
}

/// A Costmap2DROS `name` in `frame` without layers and without update thread (the test writes
/// the cells): width x height [m] at 0.05 m, origin (0, 0). Needs `frame -> base_link` in tf.
/// `extra` sets more of its parameters (e.g. `footprint` or `robot_radius`) before it starts.
inline std::unique_ptr<costmap_2d::Costmap2DROS> bareCostmap(
    const std::string& name, const std::string& frame, double width, double height, tf2_ros::Buffer& tf,
    const std::function<void(ros::NodeHandle&)>& extra = std::function<void(ros::NodeHandle&)>()) {
  ros::NodeHandle nh("~/" + name);
  if (extra) extra(nh);
  XmlRpc::XmlRpcValue no_plugins;
  no_plugins.setSize(0);
  nh.setParam("plugins", no_plugins);
  nh.setParam("global_frame", frame);
  nh.setParam("robot_base_frame", "base_link");
  nh.setParam("update_frequency", 0.0);
  nh.setParam("publish_frequency", 0.0);
  nh.setParam("width", static_cast<int>(width));
  nh.setParam("height", static_cast<int>(height));
  nh.setParam("resolution", 0.05);
  nh.setParam("origin_x", 0.0);
  nh.setParam("origin_y", 0.0);
  nh.setParam("transform_tolerance", 1000.0);
  return std::unique_ptr<costmap_2d::Costmap2DROS>(new costmap_2d::Costmap2DROS(name, tf));
}

/// Lethal trunk discs (radius [m]) at x = x0, x0 + pitch, ... and y = y0, y0 + pitch, ... inside
/// the costmap; every other cell free.
inline void drawOrchard(costmap_2d::Costmap2D& cm, double x0, double y0, double pitch,
                        double radius) {
  for (unsigned j = 0; j < cm.getSizeInCellsY(); ++j) {
    for (unsigned i = 0; i < cm.getSizeInCellsX(); ++i) {
      double wx, wy;
      cm.mapToWorld(i, j, wx, wy);
      const double kx = std::round((wx - x0) / pitch), ky = std::round((wy - y0) / pitch);
      const double tx = x0 + kx * pitch, ty = y0 + ky * pitch;
      const bool trunk = kx >= 0 && ky >= 0 && std::hypot(wx - tx, wy - ty) <= radius &&
                         tx < cm.getSizeInMetersX() - 1.0;
      cm.setCost(i, j, trunk ? costmap_2d::LETHAL_OBSTACLE : costmap_2d::FREE_SPACE);
    }
  }
}

/// Distance [m] from (x, y) to the nearest trunk centre of drawOrchard's lattice in the costmap.
inline double trunkDistance(const costmap_2d::Costmap2D& cm, double x, double y, double x0,
                            double y0, double pitch) {
  double best = 1e9;
  for (double tx = x0; tx < cm.getSizeInMetersX() - 1.0; tx += pitch)
    for (double ty = y0; ty < cm.getSizeInMetersY(); ty += pitch)
      best = std::min(best, std::hypot(x - tx, y - ty));
  return best;
}

/// One dynamic_reconfigure request (a double, int, bool or string field) to the server in
/// `ns`; the response's value of that field (as a string) in `echoed`.
template <typename T>
bool reconfigure(const std::string& ns, const std::string& field, const T& value,
                 std::string* echoed = nullptr);

template <typename T>
bool reconfigure(const std::string& ns, const std::string& field, const T& value,
                 std::string* echoed) {
  dynamic_reconfigure::Reconfigure srv;
  if (std::is_same<T, bool>::value) {
    dynamic_reconfigure::BoolParameter p;
    p.name = field;
    p.value = static_cast<bool>(value);
    srv.request.config.bools.push_back(p);
  } else if (std::is_integral<T>::value) {
    dynamic_reconfigure::IntParameter p;
    p.name = field;
    p.value = static_cast<int>(value);
    srv.request.config.ints.push_back(p);
  } else {
    dynamic_reconfigure::DoubleParameter p;
    p.name = field;
    p.value = static_cast<double>(value);
    srv.request.config.doubles.push_back(p);
  }
  if (!ros::service::waitForService(ns + "/set_parameters", ros::Duration(5.0))) return false;
  if (!ros::service::call(ns + "/set_parameters", srv)) return false;
  if (echoed) {
    std::ostringstream out;
    for (const auto& d : srv.response.config.doubles) if (d.name == field) out << d.value;
    for (const auto& d : srv.response.config.ints) if (d.name == field) out << d.value;
    for (const auto& d : srv.response.config.bools) if (d.name == field) out << (d.value ? "true" : "false");
    *echoed = out.str();
  }
  return true;
}

/// Same for a string field.
inline bool reconfigureString(const std::string& ns, const std::string& field,
                              const std::string& value, std::string* echoed = nullptr) {
  dynamic_reconfigure::Reconfigure srv;
  dynamic_reconfigure::StrParameter p;
  p.name = field;
  p.value = value;
  srv.request.config.strs.push_back(p);
  if (!ros::service::waitForService(ns + "/set_parameters", ros::Duration(5.0))) return false;
  if (!ros::service::call(ns + "/set_parameters", srv)) return false;
  if (echoed) {
    for (const auto& s : srv.response.config.strs) if (s.name == field) *echoed = s.value;
  }
  return true;
}

}  // namespace orchard_test
