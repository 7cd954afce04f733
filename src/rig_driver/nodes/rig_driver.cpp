// rig_driver node: the ROS side of the treadmill rig (rig_driver::DriverNode,
// rig_driver/driver_node.h). Exits 2 on bad parameters or a socket that cannot be set up.
#include <ros/ros.h>

#include <memory>

#include "rig_driver/driver_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rig_driver");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<rig_driver::DriverNode> node;
  try {
    node = std::make_unique<rig_driver::DriverNode>(nh, pnh);
  } catch (const sim_core::ParamError& e) {
    ROS_FATAL("rig_driver: bad parameter: %s", e.what());
    return 2;
  } catch (const rig_driver::UdpError& e) {
    ROS_FATAL("rig_driver: %s", e.what());
    return 2;
  }
  ros::MultiThreadedSpinner spinner(2);  // ~calibrate waits while topics keep flowing
  spinner.spin();
  node->shutdown();
  return 0;
}
