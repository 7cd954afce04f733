#include "trailer_dynamics/urdf_geometry.h"

#include <urdf_parser/urdf_parser.h>

namespace trailer_dynamics {

using trailer_model::CarTrailerParams;

namespace {
urdf::JointConstSharedPtr joint(const urdf::ModelInterfaceSharedPtr& m, const std::string& name) {
  urdf::JointConstSharedPtr j = m->getJoint(name);
  if (!j) {
    throw sim_core::ParamError("urdf:" + name, "robot_description has no joint '" + name +
                                                   "' (see doc/architecture.md for the structure)");
  }
  return j;
}

urdf::LinkConstSharedPtr link(const urdf::ModelInterfaceSharedPtr& m, const std::string& name) {
  urdf::LinkConstSharedPtr l = m->getLink(name);
  if (!l)
    throw sim_core::ParamError("urdf:" + name, "robot_description has no link '" + name + "'");
  if (!l->inertial) {
    throw sim_core::ParamError("urdf:" + name,
                               "link '" + name + "' of robot_description has no <inertial>");
  }
  return l;
}
}  // namespace

CarTrailerParams geometryFromUrdf(const std::string& urdf_xml, const CarTrailerParams& tyres) {
  const urdf::ModelInterfaceSharedPtr m = urdf::parseURDF(urdf_xml);
  if (!m) throw sim_core::ParamError("urdf", "robot_description is not a valid URDF document");
  CarTrailerParams p = tyres;
  const urdf::LinkConstSharedPtr car = link(m, "base_link");
  const urdf::LinkConstSharedPtr trailer = link(m, "trailer_link");
  p.m1 = car->inertial->mass;
  p.J1 = car->inertial->izz;
  p.m2 = trailer->inertial->mass;
  p.J2 = trailer->inertial->izz;
  p.e_f = joint(m, "front_left_steer_joint")->parent_to_joint_origin_transform.position.x;
  p.e_r = -joint(m, "rear_axle_joint")->parent_to_joint_origin_transform.position.x;
  p.b = -joint(m, "hitch_joint")->parent_to_joint_origin_transform.position.x;
  p.l_c = -joint(m, "trailer_joint")->parent_to_joint_origin_transform.position.x;
  p.l_2 = -joint(m, "trailer_axle_joint")->parent_to_joint_origin_transform.position.x;
  const double right =
      joint(m, "front_right_steer_joint")->parent_to_joint_origin_transform.position.x;
  if (right != p.e_f) {
    throw sim_core::ParamError(
        "urdf:front_right_steer_joint",
        "front_left_steer_joint and front_right_steer_joint must sit at the same x");
  }
  try {
    validate(p);
  } catch (const sim_core::ParamError& e) {
    throw sim_core::ParamError("urdf:" + e.key(), std::string("robot_description: ") + e.what());
  }
  return p;
}

}  // namespace trailer_dynamics
