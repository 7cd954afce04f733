// Reading a node's private namespace into a sim_core::ParamMap (the ROS side of param_map.h).
#pragma once

#include <ros/node_handle.h>

#include "sim_core/param_map.h"

namespace sim_ros {

// Every parameter below nh's namespace, flattened with '/' (ints, doubles and bools as numbers,
// strings as text).
sim_core::ParamMap loadParamMap(const ros::NodeHandle& nh);

}  // namespace sim_ros
