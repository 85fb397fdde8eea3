// move_base adapter of the improved DWA (paper eq. 8-10): nav_core::BaseLocalPlanner (and, where
// move_base_flex is found, mbf_costmap_core::CostmapController) over orchard_plugins::ImprovedDWA
// and ObstacleTracker. Thin: transforms the plan with tf2, reads odometry and the local costmap,
// feeds laser scans to the tracker, maps the planner's mode to nav_core's return values.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <base_local_planner/odometry_helper_ros.h>
#include <costmap_2d/costmap_2d_ros.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_core/base_local_planner.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#ifdef ORCHARD_WITH_DYNRECONF
#include <boost/thread/recursive_mutex.hpp>
#include <dynamic_reconfigure/server.h>
#include <orchard_plugins/ImprovedDWAPlannerConfig.h>
#endif
#ifdef ORCHARD_WITH_MBF
#include <mbf_costmap_core/costmap_controller.h>
#endif

#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/obstacle_tracker.h"

namespace orchard_plugins {

/// `orchard_plugins/ImprovedDWAPlanner`.
///
/// Parameters (`~<name>/`): every DWAParams field under its own name, `preset`, the tracker's
/// under `tracker/`, and the adapter's own: odom_topic ("odom"), laser_topics (["scan"]),
/// map_topic ("map"; "" = no static-map filtering of the tracker), scan_timeout (0.5 s),
/// plan_retransform_distance (0.02 m), plan_retransform_angle (0.01 rad), publish_markers (true),
/// footprint_from_costmap (true).
///
/// Footprint: by default the local costmap's (`getRobotFootprint()`: its `footprint` polygon or
/// `robot_radius` circle, with its `footprint_padding`), re-read every cycle so that a footprint
/// change at run time applies from the next cycle; footprint_from_costmap false makes the
/// footprint_length x footprint_width rectangle an explicit override, and a mismatch between it
/// and the costmap's inscribed / circumscribed radii is warned once.
///
/// Re-plan causes: every cycle that returns false is logged with the core's reason (throttled,
/// 1 s) and counted per cause; the counts go out on `/diagnostics` (diagnostic_msgs/
/// DiagnosticArray, one status "<name>: re-plan causes", a key per cause) at most once a second
/// while they change.
///
/// Publishes `~<name>/local_plan`, `~<name>/global_plan` (nav_msgs/Path), `~<name>/obstacles`
/// (visualization_msgs/MarkerArray: tracked obstacles and their velocities) and `~<name>/mode`
/// (visualization_msgs/Marker: the cycle's mode and threat above the robot).
///
/// computeVelocityCommands() returns false when the lateral error passes replan_lateral_error
/// (mode "replan": move_base then asks the global planner for a new plan, the paper's feedback
/// re-planning) and when no admissible command exists.
///
/// dynamic_reconfigure (cfg/ImprovedDWAPlanner.cfg, where dynamic_reconfigure is found): every
/// DWAParams field; a change that fails DWAParams::validate() is refused with a ROS_WARN and the
/// previous parameters stay (and are reported back). An accepted change applies from the next
/// cycle and resets the planner's state (threat hysteresis, progress, sub-goal), as
/// ImprovedDWA::setParams() does.
class ImprovedDWAPlanner : public nav_core::BaseLocalPlanner
#ifdef ORCHARD_WITH_MBF
    , public mbf_costmap_core::CostmapController
#endif
{
 public:
  ImprovedDWAPlanner() = default;
  ~ImprovedDWAPlanner() override = default;

  void initialize(std::string name, tf2_ros::Buffer* tf,
                  costmap_2d::Costmap2DROS* costmap_ros) override;
  /// A new global plan (any frame tf2 can transform into the local costmap's).
  bool setPlan(const std::vector<geometry_msgs::PoseStamped>& plan) override;
  /// One control cycle; see the class comment for when it returns false.
  bool computeVelocityCommands(geometry_msgs::Twist& cmd_vel) override;
  /// True once a cycle found the goal reached (position and yaw tolerances).
  bool isGoalReached() override;

#ifdef ORCHARD_WITH_MBF
  uint32_t computeVelocityCommands(const geometry_msgs::PoseStamped& pose,
                                   const geometry_msgs::TwistStamped& velocity,
                                   geometry_msgs::TwistStamped& cmd_vel,
                                   std::string& message) override;
  bool isGoalReached(double xy_tolerance, double yaw_tolerance) override;
  bool cancel() override;
#endif

  /// Cycles that returned false, per cause (the core's reason without its numbers).
  std::map<std::string, std::uint64_t> replanCauses() {
    std::lock_guard<std::mutex> guard(dwa_mutex_);
    return causes_;
  }
  /// The footprint the rollouts are checked with.
  Footprint footprint() {
    std::lock_guard<std::mutex> guard(dwa_mutex_);
    return dwa_->footprint();
  }
  /// The last cycle's result (mode, reason, scores, timings).
  const DWAResult& lastResult() const { return result_; }
  /// The parameters in force.
  DWAParams params() {
    std::lock_guard<std::mutex> guard(dwa_mutex_);
    return params_;
  }

 private:
  /// The shared body: pose in the local costmap frame, velocity in base_link.
  bool cycle(const geometry_msgs::PoseStamped& pose, double v, double w, double& v_cmd,
             double& w_cmd);
  bool updatePlanInLocalFrame();
  std::vector<Obstacle> obstaclesInLocalFrame();
  void scanCallback(const sensor_msgs::LaserScan::ConstPtr& scan, std::size_t source);
  void mapCallback(const nav_msgs::OccupancyGrid::ConstPtr& map);
  void publish(const geometry_msgs::PoseStamped& pose, const std::vector<Obstacle>& obstacles);
  /// Follows the costmap's footprint (under dwa_mutex_); warns once about a mismatch.
  void syncFootprint();
  /// Counts a false cycle's cause and publishes the counts (under dwa_mutex_).
  void countCause(const DWAResult& r);
  /// Publishes the counts on /diagnostics when they changed, at most once a second.
  void publishCauses();
#ifdef ORCHARD_WITH_DYNRECONF
  /// dynamic_reconfigure callback: validates, then swaps the parameters under dwa_mutex_.
  void reconfigure(ImprovedDWAPlannerConfig& config, uint32_t level);
#endif

  bool initialized_ = false;
  std::string name_;
  tf2_ros::Buffer* tf_ = nullptr;
  costmap_2d::Costmap2DROS* costmap_ros_ = nullptr;
  std::string local_frame_;  // the local costmap's global frame (odom)

  std::mutex dwa_mutex_;  // params_, dwa_, result_: the controller thread vs dynamic_reconfigure
  DWAParams params_;
  std::unique_ptr<ImprovedDWA> dwa_;
  DWAResult result_;
  bool goal_reached_ = false;
  bool footprint_from_costmap_ = true;
  std::vector<std::pair<double, double>> costmap_footprint_;  // last applied / compared
  bool mismatch_warned_ = false;
  std::map<std::string, std::uint64_t> causes_;
  ros::Time causes_published_;
  bool causes_dirty_ = false;
  ros::Publisher diag_pub_;
  std::atomic<bool> cancelled_{false};  // move_base_flex cancel(): stop until the next setPlan()

  // Plan in its own frame, and cached in the local frame.
  std::vector<geometry_msgs::PoseStamped> plan_;
  std::string plan_frame_;
  std::vector<double> plan_local_;  // n x 3 (x, y, yaw) in local_frame_
  Pose2D plan_tf_;                  // local <- plan transform used for plan_local_
  bool plan_local_valid_ = false;
  double retransform_distance_ = 0.02;  // [m]
  double retransform_angle_ = 0.01;     // [rad]

  // Obstacle tracking (one tracker per laser topic), in tracker_frame_.
  struct LaserSource {
    std::string topic;
    ros::Subscriber sub;
    std::unique_ptr<ObstacleTracker> tracker;
    std::vector<Obstacle> tracks;
    ros::Time stamp;
  };
  std::vector<std::unique_ptr<LaserSource>> lasers_;
  std::string tracker_frame_;
  ObstacleTrackerParams tracker_params_;
  double scan_timeout_ = 0.5;  // [s]
  ros::Subscriber map_sub_;
  std::vector<std::uint8_t> static_costs_;  // the map as costmap_2d codes (tracker_frame_)
  GridView static_map_;
  std::mutex tracks_mutex_;

  base_local_planner::OdometryHelperRos odom_helper_;
  bool publish_markers_ = true;
  ros::Publisher local_plan_pub_, global_plan_pub_, obstacles_pub_, mode_pub_;
#ifdef ORCHARD_WITH_DYNRECONF
  boost::recursive_mutex dyn_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<ImprovedDWAPlannerConfig>> dyn_server_;
#endif
};

}  // namespace orchard_plugins
