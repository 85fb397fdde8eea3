// move_base adapter of the improved A* (paper eq. 5-7): nav_core::BaseGlobalPlanner (and, where
// move_base_flex is found, mbf_costmap_core::CostmapPlanner) over orchard_plugins::ImprovedAStar.
// Thin: reads the global costmap under its lock, converts poses and parameters, publishes.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <costmap_2d/costmap_2d_ros.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_core/base_global_planner.h>
#include <ros/ros.h>
#ifdef ORCHARD_WITH_DYNRECONF
#include <boost/thread/recursive_mutex.hpp>
#include <dynamic_reconfigure/server.h>
#include <orchard_plugins/ImprovedAStarPlannerConfig.h>
#endif
#ifdef ORCHARD_WITH_MBF
#include <mbf_costmap_core/costmap_planner.h>
#endif

#include "orchard_plugins/improved_astar.h"

namespace orchard_plugins {

/// `orchard_plugins/ImprovedAStarPlanner`.
///
/// Parameters (private namespace `~<name>/`, names as AStarParams' fields, defaults from
/// AStarParams; see docs/ros.md): preset, l1, l2, l3, alpha, r_safe, inscribed_radius,
/// allow_unknown, default_tolerance, keep_side, keep_side_weight, keep_side_band, heuristic ("octile", "euclidean", "zero"), lethal_cost,
/// max_expansions, smooth, resample_step, corner_fraction, max_corner_cut, allow_inscribed, and
/// publish_clearance (bool, true), footprint_from_costmap (bool, true: inscribed_radius is the
/// layered costmap's inscribed radius, read at every plan; false: the parameter, and a mismatch
/// with the costmap is warned once at start).
///
/// Publishes `~<name>/plan` (nav_msgs/Path) and `~<name>/clearance` (nav_msgs/OccupancyGrid:
/// 100 * P(d) / P(0) of eq. 6 per cell, 0 outside r_safe) when someone listens.
///
/// dynamic_reconfigure (cfg/ImprovedAStarPlanner.cfg, where dynamic_reconfigure is found): every
/// AStarParams field; a change that fails AStarParams::validate() is refused with a ROS_WARN and
/// the previous parameters stay (and are reported back). Changes apply from the next makePlan().
class ImprovedAStarPlanner : public nav_core::BaseGlobalPlanner
#ifdef ORCHARD_WITH_MBF
    , public mbf_costmap_core::CostmapPlanner
#endif
{
 public:
  ImprovedAStarPlanner() = default;
  ImprovedAStarPlanner(std::string name, costmap_2d::Costmap2DROS* costmap_ros);
  ~ImprovedAStarPlanner() override = default;

  /// Reads the parameters and creates the publishers (a second call is ignored).
  void initialize(std::string name, costmap_2d::Costmap2DROS* costmap_ros) override;

  /// Plans in the global costmap's frame; false (and an empty plan) with the reason logged.
  bool makePlan(const geometry_msgs::PoseStamped& start, const geometry_msgs::PoseStamped& goal,
                std::vector<geometry_msgs::PoseStamped>& plan) override;
  /// Same, also giving the plan's length [m] as its cost.
  bool makePlan(const geometry_msgs::PoseStamped& start, const geometry_msgs::PoseStamped& goal,
                std::vector<geometry_msgs::PoseStamped>& plan, double& cost) override;

#ifdef ORCHARD_WITH_MBF
  /// move_base_flex: the tolerance [m] overrides default_tolerance when > 0; mbf_msgs::GetPath
  /// result codes.
  uint32_t makePlan(const geometry_msgs::PoseStamped& start, const geometry_msgs::PoseStamped& goal,
                    double tolerance, std::vector<geometry_msgs::PoseStamped>& plan, double& cost,
                    std::string& message) override;
  bool cancel() override { return false; }  // one plan() call is short; nothing to interrupt
#endif

  /// Status, reason, counts and timings of the last plan.
  const PlanResult& lastResult() const { return last_; }
  /// The parameters in force.
  AStarParams params() {
    std::lock_guard<std::mutex> guard(mutex_);
    return params_;
  }
  /// [m] the inscribed radius the last plan used (the costmap's with footprint_from_costmap).
  double inscribedRadiusInUse() {
    std::lock_guard<std::mutex> guard(mutex_);
    return planner_ ? planner_->params().inscribed_radius : params_.inscribed_radius;
  }

 private:
  /// Shared body of the makePlan overloads.
  PlanResult compute(const geometry_msgs::PoseStamped& start, const geometry_msgs::PoseStamped& goal,
                     double tolerance, std::vector<geometry_msgs::PoseStamped>& plan);
  void publishClearance(const std::string& frame, const ros::Time& stamp);
  /// footprint_from_costmap: p.inscribed_radius = the layered costmap's; else warn once when the
  /// parameter differs from it by more than 0.01 m.
  void checkFootprint(AStarParams& p);
#ifdef ORCHARD_WITH_DYNRECONF
  /// dynamic_reconfigure callback: validates, then swaps the parameters under mutex_.
  void reconfigure(ImprovedAStarPlannerConfig& config, uint32_t level);
#endif

  bool initialized_ = false;
  std::string name_;
  costmap_2d::Costmap2DROS* costmap_ros_ = nullptr;
  std::string frame_;
  std::unique_ptr<ImprovedAStar> planner_;
  AStarParams params_;
  bool publish_clearance_ = true;
  bool footprint_from_costmap_ = true;  // inscribed_radius from the layered costmap at each plan
  bool mismatch_warned_ = false;        // footprint_from_costmap false: parameter != costmap, said once
  ros::Publisher plan_pub_;
  ros::Publisher clearance_pub_;
  std::mutex mutex_;  // makePlan may be called from move_base's planner thread and a service
  PlanResult last_;
#ifdef ORCHARD_WITH_DYNRECONF
  boost::recursive_mutex dyn_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<ImprovedAStarPlannerConfig>> dyn_server_;
#endif
};

}  // namespace orchard_plugins
