// The core's Params structs filled from ROS parameters: one ROS name per C++ field (the same
// names as the Python keywords and config/*.yaml), defaults from the structs' in-class values.
#pragma once

#include <string>

#include <ros/node_handle.h>

#include "orchard_plugins/improved_astar.h"
#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/obstacle_tracker.h"
#ifdef ORCHARD_WITH_DYNRECONF
#include <orchard_plugins/ImprovedAStarPlannerConfig.h>
#include <orchard_plugins/ImprovedDWAPlannerConfig.h>
#endif

namespace orchard_plugins {
namespace ros_params {

/// DWAParams from `nh`: `preset` ("improved" or "traditional") first, then every field set.
DWAParams loadDWAParams(const ros::NodeHandle& nh);
/// ObstacleTrackerParams from `nh` (the local planner passes its `tracker/` namespace) on top of
/// the local planner's `preset`.
ObstacleTrackerParams loadTrackerParams(const ros::NodeHandle& nh, const std::string& preset);

/// A* heuristic from its ROS / dynamic_reconfigure name ("octile", "euclidean", "zero" or
/// "dijkstra"); false (and `out` unchanged) for another name.
bool parseHeuristic(const std::string& name, Heuristic& out);
/// The ROS name of a heuristic.
const char* heuristicName(Heuristic h);

#ifdef ORCHARD_WITH_DYNRECONF
/// dynamic_reconfigure config <-> Params: every field under its own name (cfg/*.cfg).
ImprovedAStarPlannerConfig toConfig(const AStarParams& p);
/// False (with `error`) when the config's heuristic name is unknown; `out` is then unchanged.
bool fromConfig(const ImprovedAStarPlannerConfig& c, AStarParams& out, std::string& error);
ImprovedDWAPlannerConfig toConfig(const DWAParams& p);
DWAParams fromConfig(const ImprovedDWAPlannerConfig& c);
#endif

}  // namespace ros_params
}  // namespace orchard_plugins
