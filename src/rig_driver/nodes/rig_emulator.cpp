// rig_emulator node: the ROS side of the emulated rig (rig_driver::EmulatorNode,
// rig_driver/emulator_node.h). Exits 2 on bad parameters, 1 when rig_rt does not answer.
#include <ros/ros.h>

#include <memory>
#include <stdexcept>

#include "rig_driver/emulator_node.h"
#include "sim_core/param_map.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rig_emulator");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<rig_driver::EmulatorNode> node;
  try {
    node = std::make_unique<rig_driver::EmulatorNode>(nh, pnh);
  } catch (const sim_core::ParamError& e) {
    ROS_FATAL("rig_emulator: bad parameter: %s", e.what());
    return 2;
  } catch (const std::runtime_error& e) {
    ROS_FATAL("rig_emulator: %s", e.what());
    return 1;
  }
  ros::spin();
  node.reset();
  return 0;
}
