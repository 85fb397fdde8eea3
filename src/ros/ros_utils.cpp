#include "ros_utils.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tf2/exceptions.h>

namespace orchard_plugins {
namespace ros_utils {

std::string stripSlash(const std::string& frame) {
  if (!frame.empty() && frame[0] == '/') return frame.substr(1);
  return frame;
}

double yawOf(const geometry_msgs::Quaternion& q) {
  const double n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (!std::isfinite(n) || n < 1e-12) return 0.0;
  // ZYX yaw; this form is invariant to the quaternion's norm
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z);
}

geometry_msgs::Quaternion quaternionOf(double yaw) {
  geometry_msgs::Quaternion q;
  q.x = 0.0;
  q.y = 0.0;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

Pose2D pose2DOf(const geometry_msgs::Pose& p) {
  return Pose2D(p.position.x, p.position.y, yawOf(p.orientation));
}

GridView gridViewOf(const costmap_2d::Costmap2D& costmap) {
  return GridView(costmap.getCharMap(), static_cast<int>(costmap.getSizeInCellsX()),
                  static_cast<int>(costmap.getSizeInCellsY()), costmap.getResolution(),
                  costmap.getOriginX(), costmap.getOriginY());
}

std::vector<geometry_msgs::PoseStamped> toPoseStamped(const std::vector<Pose2D>& poses,
                                                      const std::string& frame,
                                                      const ros::Time& stamp) {
  std::vector<geometry_msgs::PoseStamped> out;
  out.reserve(poses.size());
  for (const Pose2D& p : poses) {
    geometry_msgs::PoseStamped ps;
    ps.header.frame_id = frame;
    ps.header.stamp = stamp;
    ps.pose.position.x = p.x;
    ps.pose.position.y = p.y;
    ps.pose.orientation = quaternionOf(p.yaw);
    out.push_back(ps);
  }
  return out;
}

nav_msgs::Path toPathMsg(const std::vector<Pose2D>& poses, const std::string& frame,
                         const ros::Time& stamp) {
  nav_msgs::Path path;
  path.header.frame_id = frame;
  path.header.stamp = stamp;
  path.poses = toPoseStamped(poses, frame, stamp);
  return path;
}

nav_msgs::Path toPathMsg(const std::vector<geometry_msgs::PoseStamped>& plan,
                         const std::string& frame, const ros::Time& stamp) {
  nav_msgs::Path path;
  path.header.frame_id = frame;
  path.header.stamp = stamp;
  path.poses = plan;
  return path;
}

Pose2D pose2DOf(const geometry_msgs::Transform& t) {
  return Pose2D(t.translation.x, t.translation.y, yawOf(t.rotation));
}

Pose2D applyPlanar(const Pose2D& t, const Pose2D& p) {
  const double c = std::cos(t.yaw), s = std::sin(t.yaw);
  return Pose2D(t.x + c * p.x - s * p.y, t.y + s * p.x + c * p.y, normalizeAngle(t.yaw + p.yaw));
}

bool lookupPlanar(const tf2_ros::Buffer& tf, const std::string& target, const std::string& source,
                  const ros::Time& time, const ros::Duration& timeout, Pose2D& out,
                  std::string& err) {
  const std::string t = stripSlash(target), s = stripSlash(source);
  if (t == s) {
    out = Pose2D();
    return true;
  }
  try {
    const geometry_msgs::TransformStamped ts = tf.lookupTransform(t, s, time, timeout);
    out = pose2DOf(ts.transform);
    return out.finite();
  } catch (const tf2::TransformException& e) {
    err = e.what();
    return false;
  }
}

std::vector<double> transformPlanXYYaw(const std::vector<geometry_msgs::PoseStamped>& plan,
                                       const Pose2D& t) {
  std::vector<double> out;
  out.reserve(3 * plan.size());
  for (const geometry_msgs::PoseStamped& ps : plan) {
    const Pose2D p = applyPlanar(t, pose2DOf(ps.pose));
    out.push_back(p.x);
    out.push_back(p.y);
    out.push_back(p.yaw);
  }
  return out;
}

int nearestPoseIndex(const std::vector<double>& xyyaw, double x, double y, std::size_t from) {
  const std::size_t n = xyyaw.size() / 3;
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = from; i < n; ++i) {
    const double dx = xyyaw[3 * i] - x, dy = xyyaw[3 * i + 1] - y;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::vector<double> prunePlan(const std::vector<double>& xyyaw, double robot_x, double robot_y,
                              double keep_behind, double half_window) {
  const int nearest = nearestPoseIndex(xyyaw, robot_x, robot_y);
  if (nearest < 0) return {};
  const std::size_t n = xyyaw.size() / 3;
  // Walk back keep_behind metres of arc length from the nearest pose.
  std::size_t first = static_cast<std::size_t>(nearest);
  double back = 0.0;
  while (first > 0) {
    const double dx = xyyaw[3 * first] - xyyaw[3 * (first - 1)];
    const double dy = xyyaw[3 * first + 1] - xyyaw[3 * (first - 1) + 1];
    back += std::hypot(dx, dy);
    if (back > keep_behind) break;
    --first;
  }
  // Forward until the plan leaves the window around the robot.
  std::size_t last = static_cast<std::size_t>(nearest);
  while (last + 1 < n) {
    const double dx = xyyaw[3 * (last + 1)] - robot_x, dy = xyyaw[3 * (last + 1) + 1] - robot_y;
    if (std::fabs(dx) > half_window || std::fabs(dy) > half_window) break;
    ++last;
  }
  return std::vector<double>(xyyaw.begin() + static_cast<std::ptrdiff_t>(3 * first),
                             xyyaw.begin() + static_cast<std::ptrdiff_t>(3 * (last + 1)));
}

bool planarChanged(const Pose2D& a, const Pose2D& b, double max_translation, double max_rotation) {
  return std::hypot(a.x - b.x, a.y - b.y) > max_translation ||
         std::fabs(normalizeAngle(a.yaw - b.yaw)) > max_rotation;
}

void loadParam(const ros::NodeHandle& nh, const std::string& name, std::int64_t& value) {
  int v = static_cast<int>(std::min<std::int64_t>(value, std::numeric_limits<int>::max()));
  nh.param(name, v, v);
  value = v;
}

std::string causeKey(const std::string& reason) {
  std::size_t end = reason.find_first_of("(0123456789");
  std::string k = reason.substr(0, end);
  while (!k.empty() && (k.back() == ' ' || k.back() == ':' || k.back() == ',' || k.back() == '-' ||
                        k.back() == '.' || k.back() == ';'))
    k.pop_back();
  return k.empty() ? std::string("unknown") : k;
}

std::vector<std::pair<double, double>> polygonOf(const std::vector<geometry_msgs::Point>& footprint) {
  std::vector<std::pair<double, double>> out;
  out.reserve(footprint.size());
  for (const geometry_msgs::Point& p : footprint) out.emplace_back(p.x, p.y);
  return out;
}

}  // namespace ros_utils
}  // namespace orchard_plugins
