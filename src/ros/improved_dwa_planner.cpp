#include "improved_dwa_planner.h"

#include <algorithm>
#include <cmath>

#include <costmap_2d/footprint.h>
#include <costmap_2d/layered_costmap.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/Path.h>
#include <pluginlib/class_list_macros.hpp>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>
#ifdef ORCHARD_WITH_MBF
#include <mbf_msgs/ExePathResult.h>
#endif

#include "orchard_plugins/scan_projection.h"
#include "ros_params.h"
#include "ros_utils.h"

PLUGINLIB_EXPORT_CLASS(orchard_plugins::ImprovedDWAPlanner, nav_core::BaseLocalPlanner)
#ifdef ORCHARD_WITH_MBF
PLUGINLIB_EXPORT_CLASS(orchard_plugins::ImprovedDWAPlanner, mbf_costmap_core::CostmapController)
#endif

namespace orchard_plugins {

namespace ru = ros_utils;

void ImprovedDWAPlanner::initialize(std::string name, tf2_ros::Buffer* tf,
                                    costmap_2d::Costmap2DROS* costmap_ros) {
  if (initialized_) {
    ROS_WARN("ImprovedDWAPlanner %s is already initialized", name.c_str());
    return;
  }
  name_ = name;
  tf_ = tf;
  costmap_ros_ = costmap_ros;
  local_frame_ = ru::stripSlash(costmap_ros->getGlobalFrameID());
  ros::NodeHandle nh("~/" + name);

  params_ = ros_params::loadDWAParams(nh);
  dwa_.reset(new ImprovedDWA(params_));
  const std::string problems = dwa_->setParams(params_);
  if (!problems.empty()) {
    ROS_ERROR("ImprovedDWAPlanner %s: invalid parameters (%s); every cycle will stop the robot",
              name.c_str(), problems.c_str());
  }
  nh.param("plan_retransform_distance", retransform_distance_, retransform_distance_);
  nh.param("plan_retransform_angle", retransform_angle_, retransform_angle_);
  nh.param("scan_timeout", scan_timeout_, scan_timeout_);
  nh.param("publish_markers", publish_markers_, publish_markers_);
  nh.param("footprint_from_costmap", footprint_from_costmap_, footprint_from_costmap_);
  syncFootprint();

  std::string odom_topic = "odom";
  nh.param("odom_topic", odom_topic, odom_topic);
  odom_helper_.setOdomTopic(odom_topic);

  // Obstacle tracker: one per laser topic; in the map frame when a map is given (mapped trunks
  // are then dropped from the scans), else in the local costmap's frame.
  std::string preset = "improved";
  nh.param("preset", preset, preset);
  tracker_params_ = ros_params::loadTrackerParams(ros::NodeHandle(nh, "tracker"), preset);
  std::vector<std::string> topics{"scan"};
  nh.param("laser_topics", topics, topics);
  std::string map_topic = "map";
  nh.param("map_topic", map_topic, map_topic);
  tracker_frame_ = local_frame_;
  ros::NodeHandle gnh;
  for (std::size_t i = 0; i < topics.size(); ++i) {
    std::unique_ptr<LaserSource> src(new LaserSource);
    src->topic = topics[i];
    src->tracker.reset(new ObstacleTracker());
    const std::string err = src->tracker->setParams(tracker_params_);
    if (!err.empty()) ROS_ERROR("ImprovedDWAPlanner %s: tracker/: %s", name.c_str(), err.c_str());
    const boost::function<void(const sensor_msgs::LaserScan::ConstPtr&)> on_scan =
        [this, i](const sensor_msgs::LaserScan::ConstPtr& scan) { scanCallback(scan, i); };
    src->sub = gnh.subscribe<sensor_msgs::LaserScan>(topics[i], 2, on_scan);
    lasers_.push_back(std::move(src));
  }
  if (!map_topic.empty()) {
    map_sub_ = gnh.subscribe(map_topic, 1, &ImprovedDWAPlanner::mapCallback, this);
  }

  local_plan_pub_ = nh.advertise<nav_msgs::Path>("local_plan", 1);
  global_plan_pub_ = nh.advertise<nav_msgs::Path>("global_plan", 1);
  obstacles_pub_ = nh.advertise<visualization_msgs::MarkerArray>("obstacles", 1);
  mode_pub_ = nh.advertise<visualization_msgs::Marker>("mode", 1);
  diag_pub_ = gnh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
#ifdef ORCHARD_WITH_DYNRECONF
  // The server starts from the parameters just loaded (preset and YAML applied), not from the
  // .cfg defaults, and writes them back to the parameter server.
  dyn_server_.reset(new dynamic_reconfigure::Server<ImprovedDWAPlannerConfig>(dyn_mutex_, nh));
  {
    boost::recursive_mutex::scoped_lock lock(dyn_mutex_);
    dyn_server_->updateConfig(ros_params::toConfig(params_));
  }
  // A lambda, not boost::bind's _1 / _2 (global only when some header includes the deprecated
  // <boost/bind.hpp>).
  const dynamic_reconfigure::Server<ImprovedDWAPlannerConfig>::CallbackType cb =
      [this](ImprovedDWAPlannerConfig& config, uint32_t level) { reconfigure(config, level); };
  dyn_server_->setCallback(cb);
#endif
  initialized_ = true;
  ROS_INFO("ImprovedDWAPlanner %s: frame %s, target %.2f m/s, lookahead %.2f m, re-plan at %.2f m "
           "lateral error, %zu laser topic(s), odom %s", name.c_str(), local_frame_.c_str(),
           params_.target_vel_x, params_.lookahead, params_.replan_lateral_error, topics.size(),
           odom_topic.c_str());
}

#ifdef ORCHARD_WITH_DYNRECONF
void ImprovedDWAPlanner::reconfigure(ImprovedDWAPlannerConfig& config, uint32_t level) {
  if (level == ~0u) return;  // the server's first call: the parameters just loaded, in force
  const DWAParams p = ros_params::fromConfig(config);
  std::string problems = p.validate();
  while (!problems.empty() && (problems.back() == ' ' || problems.back() == ';')) problems.pop_back();
  std::lock_guard<std::mutex> guard(dwa_mutex_);
  if (!problems.empty()) {
    ROS_WARN("ImprovedDWAPlanner %s: dynamic_reconfigure rejected (%s); keeping the previous "
             "parameters", name_.c_str(), problems.c_str());
    config = ros_params::toConfig(params_);  // the server then reports the values in force
    return;
  }
  params_ = p;
  dwa_->setParams(params_);
  ROS_INFO("ImprovedDWAPlanner %s: reconfigured: target_vel_x %.2f m/s, max_vel_x %.2f m/s, "
           "lookahead %.2f m, replan_lateral_error %.2f m, conflict_angle %.3f rad", name_.c_str(),
           p.target_vel_x, p.max_vel_x, p.lookahead, p.replan_lateral_error, p.conflict_angle);
}
#endif

void ImprovedDWAPlanner::syncFootprint() {
  const std::vector<std::pair<double, double>> fp = ru::polygonOf(costmap_ros_->getRobotFootprint());
  if (fp == costmap_footprint_) return;
  costmap_footprint_ = fp;
  costmap_2d::LayeredCostmap* layered = costmap_ros_->getLayeredCostmap();
  const double inscribed = layered->getInscribedRadius(), circumscribed = layered->getCircumscribedRadius();
  if (!footprint_from_costmap_) {
    // The parameters' rectangle is an explicit override: say once if it is another robot.
    const Footprint& own = dwa_->footprint();
    if (!mismatch_warned_ && (std::fabs(own.inscribed - inscribed) > 0.01 ||
                              std::fabs(own.circumradius - circumscribed) > 0.01)) {
      mismatch_warned_ = true;
      ROS_WARN("ImprovedDWAPlanner %s: footprint %.2f x %.2f m (footprint_from_costmap false: "
               "inscribed %.3f m, circumscribed %.3f m) differs from the costmap's (inscribed %.3f m, "
               "circumscribed %.3f m)", name_.c_str(), params_.footprint_length, params_.footprint_width,
               own.inscribed, own.circumradius, inscribed, circumscribed);
    }
    return;
  }
  const std::string err = dwa_->setFootprint(fp);
  if (!err.empty()) {
    ROS_ERROR("ImprovedDWAPlanner %s: the costmap's footprint is not usable (%s); keeping the "
              "previous one", name_.c_str(), err.c_str());
    return;
  }
  const Footprint& f = dwa_->footprint();
  ROS_INFO("ImprovedDWAPlanner %s: footprint from the costmap: %s, inscribed %.3f m, "
           "circumscribed %.3f m (costmap: %.3f / %.3f m), %zu covering circles of %.3f m",
           name_.c_str(), f.circular ? "circle" : (std::to_string(fp.size()) + "-vertex polygon").c_str(),
           f.inscribed, f.circumradius, inscribed, circumscribed, f.cx.size(), f.circle_radius);
}

void ImprovedDWAPlanner::countCause(const DWAResult& r) {
  ++causes_[ru::causeKey(r.reason)];
  causes_dirty_ = true;
  publishCauses();
}

void ImprovedDWAPlanner::publishCauses() {
  const ros::Time now = ros::Time::now();
  if (!causes_dirty_ || (now - causes_published_).toSec() < 1.0) return;
  causes_published_ = now;
  causes_dirty_ = false;
  diagnostic_msgs::DiagnosticArray arr;
  arr.header.stamp = now;
  diagnostic_msgs::DiagnosticStatus st;
  st.level = diagnostic_msgs::DiagnosticStatus::OK;
  st.name = ros::this_node::getName() + ": " + name_ + " re-plan causes";
  st.hardware_id = name_;
  std::uint64_t total = 0;
  for (const auto& c : causes_) {
    diagnostic_msgs::KeyValue kv;
    kv.key = c.first;
    kv.value = std::to_string(c.second);
    st.values.push_back(kv);
    total += c.second;
  }
  st.message = std::to_string(total) + " cycles returned false";
  arr.status.push_back(st);
  diag_pub_.publish(arr);
}

bool ImprovedDWAPlanner::setPlan(const std::vector<geometry_msgs::PoseStamped>& plan) {
  if (!initialized_) {
    ROS_ERROR("ImprovedDWAPlanner: setPlan before initialize");
    return false;
  }
  goal_reached_ = false;
  cancelled_ = false;
  if (plan.empty()) {
    plan_.clear();
    plan_local_valid_ = false;
    return false;
  }
  plan_ = plan;
  plan_frame_ = ru::stripSlash(plan.front().header.frame_id);
  plan_local_valid_ = false;
  return true;
}

bool ImprovedDWAPlanner::updatePlanInLocalFrame() {
  Pose2D t;
  std::string err;
  if (!ru::lookupPlanar(*tf_, local_frame_, plan_frame_, ros::Time(0), ros::Duration(0.1), t, err)) {
    ROS_WARN_THROTTLE(1.0, "ImprovedDWAPlanner %s: no transform %s <- %s: %s", name_.c_str(),
                      local_frame_.c_str(), plan_frame_.c_str(), err.c_str());
    return false;
  }
  // Re-transform only when the transform moved noticeably: the core keeps its sub-goal and
  // progress state while the plan it is given stays the same array.
  if (!plan_local_valid_ ||
      ru::planarChanged(t, plan_tf_, retransform_distance_, retransform_angle_)) {
    plan_local_ = ru::transformPlanXYYaw(plan_, t);
    plan_tf_ = t;
    plan_local_valid_ = true;
  }
  return true;
}

void ImprovedDWAPlanner::mapCallback(const nav_msgs::OccupancyGrid::ConstPtr& map) {
  std::lock_guard<std::mutex> guard(tracks_mutex_);
  const std::string frame = ru::stripSlash(map->header.frame_id);
  if (std::fabs(ru::yawOf(map->info.origin.orientation)) > 1e-6) {
    ROS_WARN("ImprovedDWAPlanner %s: rotated maps are not supported; no static-map filtering",
             name_.c_str());
    return;
  }
  // OccupancyGrid -> costmap codes: >= 65 lethal, -1 unknown, else free (map_server's thresholds).
  static_costs_.resize(map->data.size());
  for (std::size_t i = 0; i < map->data.size(); ++i) {
    const int8_t v = map->data[i];
    static_costs_[i] = v < 0 ? cost::kUnknown : (v >= 65 ? cost::kLethal : cost::kFree);
  }
  static_map_ = GridView(static_costs_.data(), static_cast<int>(map->info.width),
                         static_cast<int>(map->info.height), map->info.resolution,
                         map->info.origin.position.x, map->info.origin.position.y);
  if (tracker_frame_ != frame) {
    tracker_frame_ = frame;
    for (auto& l : lasers_) {
      l->tracker->reset();
      l->tracks.clear();
    }
  }
}

void ImprovedDWAPlanner::scanCallback(const sensor_msgs::LaserScan::ConstPtr& scan,
                                      std::size_t source) {
  LaserSource& src = *lasers_[source];
  std::string frame;
  {
    std::lock_guard<std::mutex> guard(tracks_mutex_);
    frame = tracker_frame_;
  }
  // Sensor pose in the tracker frame at the scan's stamp (latest if tf has not got there yet).
  geometry_msgs::TransformStamped ts;
  const std::string sensor = ru::stripSlash(scan->header.frame_id);
  try {
    if (tf_->canTransform(frame, sensor, scan->header.stamp)) {
      ts = tf_->lookupTransform(frame, sensor, scan->header.stamp);
    } else {
      ts = tf_->lookupTransform(frame, sensor, ros::Time(0));
    }
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(2.0, "ImprovedDWAPlanner %s: scan %s: %s", name_.c_str(), src.topic.c_str(),
                      e.what());
    return;
  }
  const Pose2D sensor_pose = ru::pose2DOf(ts.transform);
  const int n = static_cast<int>(scan->ranges.size());
  // The laser at its last beam too (the stamp is the first beam's), every beam projected from
  // where it was taken, as the obstacle layer's high-fidelity projection does: a robot turning
  // during the revolution otherwise tracks its far trunks as obstacles beside them.
  std::vector<Pose2D> beams;
  // (A negative time_increment, a laser sweeping clockwise, ends before the stamp: not before 0.)
  const double end_s = scan->header.stamp.toSec() + (n - 1) * static_cast<double>(scan->time_increment);
  if (n > 1 && std::isfinite(end_s) && scan->time_increment != 0.0f && end_s > 0.0) {
    try {
      const ros::Time end(end_s);
      if (tf_->canTransform(frame, sensor, end))
        beams = beamPoses(sensor_pose, ru::pose2DOf(tf_->lookupTransform(frame, sensor, end).transform), n);
    } catch (const std::exception&) {  // tf2::TransformException, or a time out of range
      beams.clear();                    // the scan's one pose
    }
  }
  // An upside-down laser (its z axis pointing down) sweeps the other way round.
  const geometry_msgs::Quaternion& q = ts.transform.rotation;
  const bool flipped = 1.0 - 2.0 * (q.x * q.x + q.y * q.y) < 0.0;
  std::vector<float> reversed;
  const float* ranges = scan->ranges.data();
  double angle_min = scan->angle_min;
  if (flipped) {
    reversed.assign(scan->ranges.rbegin(), scan->ranges.rend());
    ranges = reversed.data();
    angle_min = -(scan->angle_min + (static_cast<double>(scan->ranges.size()) - 1.0) *
                                        scan->angle_increment);
    std::reverse(beams.begin(), beams.end());
  }
  std::lock_guard<std::mutex> guard(tracks_mutex_);
  const TrackerResult r =
      beams.empty()
          ? src.tracker->update(ranges, n, angle_min, scan->angle_increment, sensor_pose,
                                scan->header.stamp.toSec(), static_map_)
          : src.tracker->update(ranges, n, angle_min, scan->angle_increment, beams.data(),
                                scan->header.stamp.toSec(), static_map_);
  if (r.status != TrackerStatus::kOk) {
    ROS_WARN_THROTTLE(2.0, "ImprovedDWAPlanner %s: tracker (%s): %s", name_.c_str(),
                      trackerStatusName(r.status), r.reason.c_str());
    return;
  }
  src.tracks = r.tracks;
  src.stamp = scan->header.stamp;
}

std::vector<Obstacle> ImprovedDWAPlanner::obstaclesInLocalFrame() {
  std::vector<Obstacle> out;
  std::string frame;
  {
    std::lock_guard<std::mutex> guard(tracks_mutex_);
    frame = tracker_frame_;
    const ros::Time now = ros::Time::now();
    for (const auto& l : lasers_) {
      if ((now - l->stamp).toSec() > scan_timeout_) continue;  // stale tracks are not trusted
      out.insert(out.end(), l->tracks.begin(), l->tracks.end());
    }
  }
  if (out.empty() || frame == local_frame_) return out;
  Pose2D t;
  std::string err;
  if (!ru::lookupPlanar(*tf_, local_frame_, frame, ros::Time(0), ros::Duration(0.0), t, err)) {
    ROS_WARN_THROTTLE(1.0, "ImprovedDWAPlanner %s: tracks not transformed: %s", name_.c_str(),
                      err.c_str());
    return {};
  }
  const double c = std::cos(t.yaw), s = std::sin(t.yaw);
  for (Obstacle& o : out) {
    const Pose2D p = ru::applyPlanar(t, Pose2D(o.x, o.y, 0.0));
    const double vx = c * o.vx - s * o.vy, vy = s * o.vx + c * o.vy;
    o.x = p.x;
    o.y = p.y;
    o.vx = vx;
    o.vy = vy;
  }
  return out;
}

bool ImprovedDWAPlanner::cycle(const geometry_msgs::PoseStamped& pose, double v, double w,
                               double& v_cmd, double& w_cmd) {
  v_cmd = 0.0;
  w_cmd = 0.0;
  if (cancelled_) return false;
  if (plan_.empty()) {
    ROS_WARN_THROTTLE(1.0, "ImprovedDWAPlanner %s: no plan", name_.c_str());
    return false;
  }
  if (!updatePlanInLocalFrame()) return false;
  const std::vector<Obstacle> obstacles = obstaclesInLocalFrame();
  const Pose2D p = ru::pose2DOf(pose.pose);
  std::lock_guard<std::mutex> guard(dwa_mutex_);
  syncFootprint();
  publishCauses();  // counts left from an earlier cycle (at most 1 Hz)
  {
    costmap_2d::Costmap2D* costmap = costmap_ros_->getCostmap();
    boost::unique_lock<costmap_2d::Costmap2D::mutex_t> lock(*costmap->getMutex());
    dwa_->compute(ru::gridViewOf(*costmap), p, v, w, plan_local_.data(), plan_local_.size() / 3,
                  obstacles, result_);
  }
  publish(pose, obstacles);
  switch (result_.mode) {
    case DWAMode::kGoalReached:
      goal_reached_ = true;
      return true;
    case DWAMode::kReplan:
      // The core's own reason (lateral error, blocked after an escape, ...), not a guess.
      countCause(result_);
      ROS_INFO_THROTTLE(1.0, "ImprovedDWAPlanner %s: asking for a new plan: %s (lateral error %.2f m)",
                        name_.c_str(), result_.reason.c_str(), result_.lateral_error);
      return false;
    case DWAMode::kNoValidCommand:
      countCause(result_);
      ROS_WARN_THROTTLE(1.0, "ImprovedDWAPlanner %s: no valid command: %s", name_.c_str(),
                        result_.reason.c_str());
      return false;
    default:
      v_cmd = result_.v;
      w_cmd = result_.w;
      if (result_.mode == DWAMode::kStop || result_.mode == DWAMode::kWarn) {
        ROS_INFO_THROTTLE(1.0, "ImprovedDWAPlanner %s: %s (threat %.2f /s): %s", name_.c_str(),
                          dwaModeName(result_.mode), result_.threat, result_.reason.c_str());
      }
      return true;
  }
}

bool ImprovedDWAPlanner::computeVelocityCommands(geometry_msgs::Twist& cmd_vel) {
  cmd_vel = geometry_msgs::Twist();
  if (!initialized_) {
    ROS_ERROR("ImprovedDWAPlanner: computeVelocityCommands before initialize");
    return false;
  }
  geometry_msgs::PoseStamped pose;
  if (!costmap_ros_->getRobotPose(pose)) {
    ROS_WARN_THROTTLE(1.0, "ImprovedDWAPlanner %s: no robot pose", name_.c_str());
    return false;
  }
  geometry_msgs::PoseStamped vel;
  odom_helper_.getRobotVel(vel);
  double v_cmd = 0.0, w_cmd = 0.0;
  const bool ok = cycle(pose, vel.pose.position.x, ru::yawOf(vel.pose.orientation), v_cmd, w_cmd);
  cmd_vel.linear.x = v_cmd;
  cmd_vel.angular.z = w_cmd;
  return ok;
}

bool ImprovedDWAPlanner::isGoalReached() { return initialized_ && goal_reached_; }

#ifdef ORCHARD_WITH_MBF
uint32_t ImprovedDWAPlanner::computeVelocityCommands(const geometry_msgs::PoseStamped& pose,
                                                     const geometry_msgs::TwistStamped& velocity,
                                                     geometry_msgs::TwistStamped& cmd_vel,
                                                     std::string& message) {
  cmd_vel = geometry_msgs::TwistStamped();
  if (!initialized_) {
    message = "planner not initialized";
    return mbf_msgs::ExePathResult::NOT_INITIALIZED;
  }
  cmd_vel.header.stamp = ros::Time::now();
  cmd_vel.header.frame_id = costmap_ros_->getBaseFrameID();
  double v_cmd = 0.0, w_cmd = 0.0;
  const bool ok = cycle(pose, velocity.twist.linear.x, velocity.twist.angular.z, v_cmd, w_cmd);
  cmd_vel.twist.linear.x = v_cmd;
  cmd_vel.twist.angular.z = w_cmd;
  message = result_.reason;
  if (cancelled_) {
    message = "cancelled";
    return mbf_msgs::ExePathResult::CANCELED;
  }
  if (ok) return mbf_msgs::ExePathResult::SUCCESS;
  if (plan_.empty()) return mbf_msgs::ExePathResult::INVALID_PATH;
  if (result_.mode == DWAMode::kReplan) return mbf_msgs::ExePathResult::MISSED_PATH;
  return mbf_msgs::ExePathResult::NO_VALID_CMD;
}

bool ImprovedDWAPlanner::isGoalReached(double /*xy_tolerance*/, double /*yaw_tolerance*/) {
  return isGoalReached();  // the planner's own xy_goal_tolerance / yaw_goal_tolerance decide
}

bool ImprovedDWAPlanner::cancel() {
  // Called from move_base_flex's action thread while the controller thread may be in a cycle:
  // only a flag here; cycles stop the robot until the next setPlan().
  cancelled_ = true;
  return true;
}
#endif

void ImprovedDWAPlanner::publish(const geometry_msgs::PoseStamped& pose,
                                 const std::vector<Obstacle>& obstacles) {
  const ros::Time now = ros::Time::now();
  if (local_plan_pub_.getNumSubscribers() > 0) {
    std::vector<Pose2D> traj;
    traj.reserve(result_.trajectory.size());
    for (const TrajPose& t : result_.trajectory) traj.emplace_back(t.x, t.y, t.yaw);
    local_plan_pub_.publish(ru::toPathMsg(traj, local_frame_, now));
  }
  if (global_plan_pub_.getNumSubscribers() > 0) {
    const double half = 0.5 * std::max(costmap_ros_->getCostmap()->getSizeInMetersX(),
                                       costmap_ros_->getCostmap()->getSizeInMetersY());
    const std::vector<double> pruned =
        ru::prunePlan(plan_local_, pose.pose.position.x, pose.pose.position.y, 0.5, half);
    std::vector<Pose2D> poses;
    for (std::size_t i = 0; i + 2 < pruned.size(); i += 3)
      poses.emplace_back(pruned[i], pruned[i + 1], pruned[i + 2]);
    global_plan_pub_.publish(ru::toPathMsg(poses, local_frame_, now));
  }
  if (!publish_markers_) return;
  if (obstacles_pub_.getNumSubscribers() > 0) {
    visualization_msgs::MarkerArray arr;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    arr.markers.push_back(clear);
    int id = 0;
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const Obstacle& o = obstacles[i];
      const bool threat = static_cast<int>(i) == result_.threat_obstacle;
      visualization_msgs::Marker m;
      m.header.frame_id = local_frame_;
      m.header.stamp = now;
      m.ns = "tracks";
      m.id = id++;
      m.type = visualization_msgs::Marker::CYLINDER;
      m.pose.position.x = o.x;
      m.pose.position.y = o.y;
      m.pose.position.z = 0.25;
      m.pose.orientation.w = 1.0;
      m.scale.x = m.scale.y = 2.0 * o.radius;
      m.scale.z = 0.5;
      m.color.a = 0.7f;
      m.color.r = threat ? 1.0f : 0.2f;
      m.color.g = threat ? 0.2f : 0.6f;
      m.color.b = 1.0f - m.color.r;
      arr.markers.push_back(m);
      visualization_msgs::Marker a = m;
      a.ns = "velocities";
      a.id = id++;
      a.type = visualization_msgs::Marker::ARROW;
      a.points.resize(2);
      a.points[0].x = o.x;
      a.points[0].y = o.y;
      a.points[1].x = o.x + o.vx;  // 1 s of motion
      a.points[1].y = o.y + o.vy;
      a.pose = geometry_msgs::Pose();
      a.pose.orientation.w = 1.0;
      a.scale.x = 0.04;
      a.scale.y = 0.08;
      a.scale.z = 0.0;
      arr.markers.push_back(a);
    }
    obstacles_pub_.publish(arr);
  }
  if (mode_pub_.getNumSubscribers() > 0) {
    visualization_msgs::Marker m;
    m.header.frame_id = local_frame_;
    m.header.stamp = now;
    m.ns = "mode";
    m.id = 0;
    m.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    m.pose.position = pose.pose.position;
    m.pose.position.z += 0.8;
    m.pose.orientation.w = 1.0;
    m.scale.z = 0.25;
    char text[96];
    std::snprintf(text, sizeof(text), "%s  T=%.2f/s  e=%.2fm", dwaModeName(result_.mode),
                  result_.threat, result_.lateral_error);
    m.text = text;
    m.color.a = 1.0f;
    m.color.r = result_.threat_level == ThreatLevel::kNone ? 0.2f : 1.0f;
    m.color.g = result_.threat_level == ThreatLevel::kStop ? 0.1f : 0.9f;
    m.color.b = 0.2f;
    mode_pub_.publish(m);
  }
}

}  // namespace orchard_plugins
