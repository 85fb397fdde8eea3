#include "improved_astar_planner.h"

#include <algorithm>
#include <cmath>

#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <pluginlib/class_list_macros.hpp>
#ifdef ORCHARD_WITH_MBF
#include <mbf_msgs/GetPathResult.h>
#endif

#include "ros_params.h"
#include "ros_utils.h"

PLUGINLIB_EXPORT_CLASS(orchard_plugins::ImprovedAStarPlanner, nav_core::BaseGlobalPlanner)
#ifdef ORCHARD_WITH_MBF
PLUGINLIB_EXPORT_CLASS(orchard_plugins::ImprovedAStarPlanner, mbf_costmap_core::CostmapPlanner)
#endif

namespace orchard_plugins {

namespace {

/// AStarParams from ~<name>/: the preset first, then every field that is set.
AStarParams loadParams(const ros::NodeHandle& nh) {
  std::string preset = "improved";
  nh.param("preset", preset, preset);
  AStarParams p;
  try {
    p = AStarParams::preset(preset);
  } catch (const std::exception& e) {
    ROS_ERROR("%s/preset: %s; using \"improved\"", nh.getNamespace().c_str(), e.what());
  }
  using ros_params::heuristicName;
  using ros_params::parseHeuristic;
  using ros_utils::loadParam;
  loadParam(nh, "l1", p.l1);
  loadParam(nh, "l2", p.l2);
  loadParam(nh, "l3", p.l3);
  loadParam(nh, "alpha", p.alpha);
  loadParam(nh, "r_safe", p.r_safe);
  loadParam(nh, "inscribed_radius", p.inscribed_radius);
  loadParam(nh, "allow_unknown", p.allow_unknown);
  loadParam(nh, "allow_inscribed", p.allow_inscribed);
  loadParam(nh, "default_tolerance", p.default_tolerance);
  loadParam(nh, "keep_side", p.keep_side);
  loadParam(nh, "keep_side_weight", p.keep_side_weight);
  loadParam(nh, "keep_side_band", p.keep_side_band);
  loadParam(nh, "path_check_clearance", p.path_check_clearance);
  loadParam(nh, "min_trunk_clearance", p.min_trunk_clearance);
  loadParam(nh, "escape_start", p.escape_start);
  std::string h = heuristicName(p.heuristic);
  nh.param("heuristic", h, h);
  if (!parseHeuristic(h, p.heuristic)) {
    ROS_ERROR("%s/heuristic \"%s\" is not octile, euclidean or zero; keeping %s",
              nh.getNamespace().c_str(), h.c_str(), heuristicName(p.heuristic));
  }
  loadParam(nh, "lethal_cost", p.lethal_cost);
  loadParam(nh, "max_expansions", p.max_expansions);
  loadParam(nh, "smooth", p.smooth);
  loadParam(nh, "resample_step", p.resample_step);
  loadParam(nh, "corner_fraction", p.corner_fraction);
  loadParam(nh, "max_corner_cut", p.max_corner_cut);
  return p;
}

}  // namespace

ImprovedAStarPlanner::ImprovedAStarPlanner(std::string name, costmap_2d::Costmap2DROS* costmap_ros) {
  initialize(name, costmap_ros);
}

void ImprovedAStarPlanner::initialize(std::string name, costmap_2d::Costmap2DROS* costmap_ros) {
  if (initialized_) {
    ROS_WARN("ImprovedAStarPlanner %s is already initialized", name.c_str());
    return;
  }
  name_ = name;
  costmap_ros_ = costmap_ros;
  frame_ = ros_utils::stripSlash(costmap_ros->getGlobalFrameID());
  ros::NodeHandle nh("~/" + name);
  params_ = loadParams(nh);
  const std::string problems = params_.validate();
  if (!problems.empty()) {
    ROS_ERROR("ImprovedAStarPlanner %s: invalid parameters (%s); every plan will fail",
              name.c_str(), problems.c_str());
  }
  nh.param("publish_clearance", publish_clearance_, publish_clearance_);
  nh.param("footprint_from_costmap", footprint_from_costmap_, footprint_from_costmap_);
  {
    AStarParams p = params_;  // the parameter stays what the server reports
    checkFootprint(p);
  }
  planner_.reset(new ImprovedAStar(params_));
  plan_pub_ = nh.advertise<nav_msgs::Path>("plan", 1);
  clearance_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("clearance", 1, true);
#ifdef ORCHARD_WITH_DYNRECONF
  // The server starts from the parameters just loaded (preset and YAML applied), not from the
  // .cfg defaults, and writes them back to the parameter server.
  dyn_server_.reset(new dynamic_reconfigure::Server<ImprovedAStarPlannerConfig>(dyn_mutex_, nh));
  {
    boost::recursive_mutex::scoped_lock lock(dyn_mutex_);
    dyn_server_->updateConfig(ros_params::toConfig(params_));
  }
  // A lambda, not boost::bind's _1 / _2 (global only when some header includes the deprecated
  // <boost/bind.hpp>).
  const dynamic_reconfigure::Server<ImprovedAStarPlannerConfig>::CallbackType cb =
      [this](ImprovedAStarPlannerConfig& config, uint32_t level) { reconfigure(config, level); };
  dyn_server_->setCallback(cb);
#endif
  initialized_ = true;
  ROS_INFO("ImprovedAStarPlanner %s: frame %s, r_safe %.2f m, l3 %.2f, alpha %.1f /m, "
           "default_tolerance %.2f m, smooth %s", name.c_str(), frame_.c_str(), params_.r_safe,
           params_.l3, params_.alpha, params_.default_tolerance, params_.smooth ? "on" : "off");
}

void ImprovedAStarPlanner::checkFootprint(AStarParams& p) {
  // The robot is the costmap's (its footprint or robot_radius, with its footprint_padding): the
  // radius behind its INSCRIBED cells, read at each plan so a footprint change applies at once.
  const double costmap_r = costmap_ros_->getLayeredCostmap()->getInscribedRadius();
  if (!std::isfinite(costmap_r) || costmap_r < 0.0) return;
  if (footprint_from_costmap_) {
    p.inscribed_radius = costmap_r;
  } else if (!mismatch_warned_ && std::fabs(costmap_r - p.inscribed_radius) > 0.01) {
    // The parameter is an explicit override: say once that it is another robot.
    mismatch_warned_ = true;
    ROS_WARN("ImprovedAStarPlanner %s: inscribed_radius %.3f m (footprint_from_costmap false) "
             "differs from the costmap's inscribed radius %.3f m", name_.c_str(), p.inscribed_radius,
             costmap_r);
  }
}

#ifdef ORCHARD_WITH_DYNRECONF
void ImprovedAStarPlanner::reconfigure(ImprovedAStarPlannerConfig& config, uint32_t level) {
  std::lock_guard<std::mutex> guard(mutex_);
  AStarParams p = params_;
  std::string problems;
  if (ros_params::fromConfig(config, p, problems)) problems = p.validate();
  if (!problems.empty()) {
    ROS_WARN("ImprovedAStarPlanner %s: dynamic_reconfigure rejected (%s); keeping the previous "
             "parameters", name_.c_str(), problems.c_str());
    config = ros_params::toConfig(params_);  // the server then reports the values in force
    return;
  }
  if (level != ~0u) {  // ~0: the server's first call, with the parameters just loaded
    ROS_INFO("ImprovedAStarPlanner %s: reconfigured: r_safe %.2f m, l3 %.2f, alpha %.1f /m, "
             "default_tolerance %.2f m, heuristic %s, smooth %s", name_.c_str(), p.r_safe, p.l3,
             p.alpha, p.default_tolerance, ros_params::heuristicName(p.heuristic),
             p.smooth ? "on" : "off");
  }
  params_ = p;
  planner_->setParams(params_);
}
#endif

bool ImprovedAStarPlanner::makePlan(const geometry_msgs::PoseStamped& start,
                                    const geometry_msgs::PoseStamped& goal,
                                    std::vector<geometry_msgs::PoseStamped>& plan) {
  return compute(start, goal, -1.0, plan).ok();
}

bool ImprovedAStarPlanner::makePlan(const geometry_msgs::PoseStamped& start,
                                    const geometry_msgs::PoseStamped& goal,
                                    std::vector<geometry_msgs::PoseStamped>& plan, double& cost) {
  const PlanResult r = compute(start, goal, -1.0, plan);
  cost = r.ok() ? r.length : 0.0;
  return r.ok();
}

#ifdef ORCHARD_WITH_MBF
uint32_t ImprovedAStarPlanner::makePlan(const geometry_msgs::PoseStamped& start,
                                        const geometry_msgs::PoseStamped& goal, double tolerance,
                                        std::vector<geometry_msgs::PoseStamped>& plan, double& cost,
                                        std::string& message) {
  const PlanResult r = compute(start, goal, tolerance, plan);
  cost = r.ok() ? r.length : 0.0;
  message = r.message;
  // Codes of mbf_msgs 0.4 (Melodic / Noetic releases); the later BLOCKED_START / BLOCKED_GOAL
  // are not used so that both compile.
  switch (r.status) {
    case PlanStatus::kOk: return mbf_msgs::GetPathResult::SUCCESS;
    case PlanStatus::kStartOffMap:
    case PlanStatus::kGoalOffMap: return mbf_msgs::GetPathResult::OUT_OF_MAP;
    case PlanStatus::kNonFiniteStart:
    case PlanStatus::kStartOccupied: return mbf_msgs::GetPathResult::INVALID_START;
    case PlanStatus::kNonFiniteGoal:
    case PlanStatus::kGoalOccupied: return mbf_msgs::GetPathResult::INVALID_GOAL;
    case PlanStatus::kNoPath: return mbf_msgs::GetPathResult::NO_PATH_FOUND;
    case PlanStatus::kExpansionLimit: return mbf_msgs::GetPathResult::PAT_EXCEEDED;
    case PlanStatus::kInvalidMap:
    case PlanStatus::kEmptyMap:
    case PlanStatus::kInvalidResolution: return mbf_msgs::GetPathResult::MAP_ERROR;
    case PlanStatus::kInvalidParams: return mbf_msgs::GetPathResult::INTERNAL_ERROR;
  }
  return mbf_msgs::GetPathResult::INTERNAL_ERROR;
}
#endif

PlanResult ImprovedAStarPlanner::compute(const geometry_msgs::PoseStamped& start,
                                      const geometry_msgs::PoseStamped& goal, double tolerance,
                                      std::vector<geometry_msgs::PoseStamped>& plan) {
  plan.clear();
  PlanResult r;
  if (!initialized_) {
    r.status = PlanStatus::kInvalidParams;
    r.message = "planner not initialized";
    ROS_ERROR("ImprovedAStarPlanner: makePlan before initialize");
    return r;
  }
  std::lock_guard<std::mutex> guard(mutex_);
  const std::string gf = ros_utils::stripSlash(goal.header.frame_id);
  const std::string sf = ros_utils::stripSlash(start.header.frame_id);
  if (gf != frame_ || sf != frame_) {
    r.status = PlanStatus::kInvalidMap;
    r.message = "start (" + sf + ") and goal (" + gf + ") must be in the costmap frame " + frame_;
    ROS_ERROR("ImprovedAStarPlanner %s: %s", name_.c_str(), r.message.c_str());
    last_ = r;
    return r;
  }
  // The parameters of this call: the request's tolerance, and (by default) the robot the
  // costmap describes now (its inscribed radius follows footprint changes at run time).
  AStarParams p = params_;
  if (tolerance > 0.0) p.default_tolerance = tolerance;
  checkFootprint(p);
  if (p.default_tolerance != planner_->params().default_tolerance ||
      p.inscribed_radius != planner_->params().inscribed_radius ||
      !planner_->params().validate().empty()) {
    if (p.inscribed_radius != planner_->params().inscribed_radius) {
      if (footprint_from_costmap_) {
        ROS_INFO("ImprovedAStarPlanner %s: inscribed radius %.3f m from the costmap's footprint "
                 "(the parameter's %.3f m is not used: footprint_from_costmap)", name_.c_str(),
                 p.inscribed_radius, params_.inscribed_radius);
      } else {
        ROS_INFO("ImprovedAStarPlanner %s: inscribed radius %.3f m (parameter)", name_.c_str(),
                 p.inscribed_radius);
      }
    }
    planner_->setParams(p);
  }

  const Pose2D s = ros_utils::pose2DOf(start.pose);
  const Pose2D g = ros_utils::pose2DOf(goal.pose);
  {
    costmap_2d::Costmap2D* costmap = costmap_ros_->getCostmap();
    boost::unique_lock<costmap_2d::Costmap2D::mutex_t> lock(*costmap->getMutex());
    r = planner_->plan(ros_utils::gridViewOf(*costmap), s, g);
  }
  const ros::Time now = ros::Time::now();
  if (r.ok()) {
    plan = ros_utils::toPoseStamped(r.poses, frame_, now);
    // The goal's own orientation (and exact position when it was not moved by the tolerance).
    if (!plan.empty()) {
      plan.back().pose.orientation = goal.pose.orientation;
      if (!r.goal_adjusted) plan.back().pose.position = goal.pose.position;
    }
    ROS_DEBUG("ImprovedAStarPlanner %s: %zu poses, %.2f m, min clearance %.2f m, %lld expansions, "
              "%.1f ms", name_.c_str(), plan.size(), r.length, r.min_clearance,
              static_cast<long long>(r.expansions), r.compute_ms);
  } else {
    ROS_WARN_THROTTLE(1.0, "ImprovedAStarPlanner %s: no plan (%s): %s", name_.c_str(),
                      planStatusName(r.status), r.message.c_str());
  }
  plan_pub_.publish(ros_utils::toPathMsg(plan, frame_, now));
  if (publish_clearance_ && clearance_pub_.getNumSubscribers() > 0) publishClearance(frame_, now);
  last_ = r;
  return r;
}

void ImprovedAStarPlanner::publishClearance(const std::string& frame, const ros::Time& stamp) {
  // The planner's eq. 6 penalty P(d) (clearancePenalty), shown as 100 P(d) / P(0); P(0) is taken
  // without the d < r_safe cut-off so that r_safe = 0 shows an empty grid, not 0 / 0.
  const DistanceField& df = planner_->distanceField();
  if (df.width() == 0) return;
  nav_msgs::OccupancyGrid grid;
  grid.header.frame_id = frame;
  grid.header.stamp = stamp;
  grid.info.resolution = static_cast<float>(df.resolution());
  grid.info.width = static_cast<unsigned>(df.width());
  grid.info.height = static_cast<unsigned>(df.height());
  grid.info.origin.position.x = df.originX();
  grid.info.origin.position.y = df.originY();
  grid.info.origin.orientation.w = 1.0;
  grid.data.resize(static_cast<std::size_t>(df.width()) * static_cast<std::size_t>(df.height()));
  const double p0 = std::exp(params_.alpha * params_.r_safe);
  const std::vector<float>& d = df.data();
  for (std::size_t i = 0; i < grid.data.size(); ++i) {
    const double p = clearancePenalty(params_.alpha, params_.r_safe, static_cast<double>(d[i]));
    grid.data[i] = static_cast<int8_t>(std::lround(std::min(100.0, 100.0 * p / p0)));
  }
  clearance_pub_.publish(grid);
}

}  // namespace orchard_plugins
