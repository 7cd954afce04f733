// Nodelet wrapper of ControllerNode: plant and controller in one manager exchange messages as
// shared pointers (no serialisation).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "trailer_control/controller_node.h"

namespace trailer_control {

class ControllerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      node_ = std::make_unique<ControllerNode>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("trailer_controller: %s; the controller does not run", e.what());
    }
  }
  std::unique_ptr<ControllerNode> node_;
};

}  // namespace trailer_control

PLUGINLIB_EXPORT_CLASS(trailer_control::ControllerNodelet, nodelet::Nodelet)
