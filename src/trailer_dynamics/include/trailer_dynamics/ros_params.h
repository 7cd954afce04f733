// Reading a node's private namespace into a ParamMap (the ROS side of param_map.h).
#pragma once

#include <ros/node_handle.h>

#include "trailer_dynamics/param_map.h"

namespace trailer_dynamics {

// Every parameter below nh's namespace, flattened with '/' (ints, doubles and bools as numbers,
// strings as text).
ParamMap loadParamMap(const ros::NodeHandle& nh);

}  // namespace trailer_dynamics
