// The plant as a nodelet, so plant and controller can share one manager (zero-copy).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "trailer_dynamics/plant_node.h"

namespace trailer_dynamics {

class PlantNodelet : public nodelet::Nodelet {
 public:
  ~PlantNodelet() override { plant_.reset(); }

 private:
  void onInit() override {
    try {
      plant_ = std::make_unique<PlantNode>(getMTNodeHandle(), getMTPrivateNodeHandle());
      plant_->start();
    } catch (const sim_core::ParamError& e) {
      NODELET_FATAL("trailer_plant: bad parameter: %s", e.what());
    }
  }
  std::unique_ptr<PlantNode> plant_;
};

}  // namespace trailer_dynamics

PLUGINLIB_EXPORT_CLASS(trailer_dynamics::PlantNodelet, nodelet::Nodelet)
