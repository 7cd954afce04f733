// vsc_controller node: the delayed yaw-moment controller of paper 003 under ROS
// (vsc_delay::ControllerNode, vsc_delay/controller_node.h). Exits 2 on bad parameters, 1 on
// other errors.
#include <ros/ros.h>

#include <exception>

#include "sim_core/param_map.h"
#include "vsc_delay/controller_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "vsc_controller");
  try {
    vsc_delay::ControllerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const sim_core::ParamError& e) {
    ROS_FATAL("vsc_controller: %s", e.what());
    return 2;
  } catch (const std::exception& e) {
    ROS_FATAL("vsc_controller: %s", e.what());
    return 1;
  }
  return 0;
}
