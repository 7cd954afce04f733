// Car-trailer steering controller node (paper 000 eq. 15 with feedback delay). See
// trailer_control/controller_node.h for topics and parameters.
#include <ros/ros.h>

#include "trailer_control/controller_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "trailer_controller");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<trailer_control::ControllerNode> node;
  try {
    node = std::make_unique<trailer_control::ControllerNode>(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("trailer_controller: %s", e.what());
    return 2;
  }
  ros::spin();
  return 0;
}
