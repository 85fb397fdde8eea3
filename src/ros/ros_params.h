// The core's Params structs filled from ROS parameters: one ROS name per C++ field (the same
// names as the Python keywords and config/*.yaml), defaults from the structs' in-class values.
#pragma once

#include <string>

#include <ros/node_handle.h>

#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/obstacle_tracker.h"

namespace orchard_plugins {
namespace ros_params {

/// DWAParams from `nh`: `preset` ("improved" or "traditional") first, then every field set.
DWAParams loadDWAParams(const ros::NodeHandle& nh);
/// ObstacleTrackerParams from `nh` (the local planner passes its `tracker/` namespace).
ObstacleTrackerParams loadTrackerParams(const ros::NodeHandle& nh);

}  // namespace ros_params
}  // namespace orchard_plugins
