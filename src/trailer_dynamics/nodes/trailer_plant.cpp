// Car-trailer plant simulation node (paper 000). See doc/architecture.md for its contract.
#include <ros/ros.h>

#include "trailer_dynamics/plant_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "trailer_plant");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<trailer_dynamics::PlantNode> plant;
  try {
    plant = std::make_unique<trailer_dynamics::PlantNode>(nh, pnh);
  } catch (const sim_core::ParamError& e) {
    ROS_FATAL("trailer_plant: bad parameter: %s", e.what());
    return 2;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  plant->start();
  while (ros::ok() && !plant->finished()) ros::WallDuration(0.01).sleep();
  plant.reset();
  ros::shutdown();
  return 0;
}
