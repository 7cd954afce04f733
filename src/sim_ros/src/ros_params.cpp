#include "sim_ros/ros_params.h"

#include <xmlrpcpp/XmlRpcValue.h>

namespace sim_ros {

namespace {
void flatten(XmlRpc::XmlRpcValue& v, const std::string& key, sim_core::ParamMap& out) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeStruct:
      for (auto& kv : v) flatten(kv.second, key.empty() ? kv.first : key + "/" + kv.first, out);
      break;
    case XmlRpc::XmlRpcValue::TypeDouble:
      out.numbers[key] = static_cast<double>(v);
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      out.numbers[key] = static_cast<int>(v);
      break;
    case XmlRpc::XmlRpcValue::TypeBoolean:
      out.numbers[key] = static_cast<bool>(v) ? 1.0 : 0.0;
      break;
    case XmlRpc::XmlRpcValue::TypeString:
      out.text[key] = static_cast<std::string>(v);
      break;
    default:
      out.text[key] = "<unsupported type>";
  }
}
}  // namespace

sim_core::ParamMap loadParamMap(const ros::NodeHandle& nh) {
  sim_core::ParamMap out;
  out.origin = nh.getNamespace();
  XmlRpc::XmlRpcValue all;
  if (nh.getParam(nh.getNamespace(), all)) flatten(all, "", out);
  return out;
}

}  // namespace sim_ros
