// vsc_plant node: the bicycle plant of paper 003 under ROS (vsc_delay::PlantNode,
// vsc_delay/plant_node.h). Exits 2 on bad parameters, 1 on other errors.
#include <ros/ros.h>

#include <exception>

#include "sim_core/param_map.h"
#include "vsc_delay/plant_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "vsc_plant");
  try {
    vsc_delay::PlantNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const sim_core::ParamError& e) {
    ROS_FATAL("vsc_plant: %s", e.what());
    return 2;
  } catch (const std::exception& e) {
    ROS_FATAL("vsc_plant: %s", e.what());
    return 1;
  }
  return 0;
}
