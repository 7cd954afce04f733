// Reading a node's private namespace into a sim_core::ParamMap (the ROS side of param_map.h).
#pragma once

#include <ros/node_handle.h>

#include "sim_core/param_map.h"

namespace sim_ros {

// Every parameter below nh's namespace, flattened with '/' (ints, doubles and bools as numbers,
// strings as text). The map's origin is the namespace ("/trailer_plant"), for its errors.
sim_core::ParamMap loadParamMap(const ros::NodeHandle& nh);

// Records the keys a dynamic_reconfigure server of `Config` (a generated <Name>Config class)
// sets in the node's namespace, one per parameter of the .cfg, as known: they are still there
// when the node is started again, and must not count as unknown keys.
template <class Config>
void declareReconfigureKeys(const sim_core::ParamMap& map) {
  for (const auto& d : Config::__getParamDescriptions__()) map.declare(d->name);
}

// loadParamMap, with the keys of the node's dynamic_reconfigure server declared.
template <class Config>
sim_core::ParamMap loadParamMap(const ros::NodeHandle& nh) {
  sim_core::ParamMap map = loadParamMap(nh);
  declareReconfigureKeys<Config>(map);
  return map;
}

}  // namespace sim_ros
