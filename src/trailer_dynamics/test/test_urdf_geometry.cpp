// The URDF path gives the same numbers as the parameter path: a URDF written here from
// Table 1 of paper 000 (structure of doc/architecture.md) is read back through urdfdom.
#include <gtest/gtest.h>

#include <sstream>

#include "trailer_dynamics/urdf_geometry.h"

using namespace trailer_dynamics;
using namespace trailer_model;

namespace {
std::string urdfFor(const CarTrailerParams& p, bool with_hitch = true) {
  std::ostringstream u;
  auto link = [&](const std::string& name, double mass, double izz) {
    u << "<link name='" << name << "'>";
    if (mass > 0) {
      u << "<inertial><mass value='" << mass << "'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' "
        << "iyz='0' izz='" << izz << "'/></inertial>";
    }
    u << "</link>";
  };
  auto joint = [&](const std::string& name, const std::string& type, const std::string& parent,
                   const std::string& child, double x, double y) {
    u << "<joint name='" << name << "' type='" << type << "'><parent link='" << parent
      << "'/><child link='" << child << "'/><origin xyz='" << x << " " << y << " 0'/>";
    if (type == "revolute") {
      u << "<axis xyz='0 0 1'/><limit lower='-1.5' upper='1.5' effort='1' velocity='1'/>";
    }
    u << "</joint>";
  };
  u.precision(17);
  u << "<?xml version='1.0'?><robot name='car_trailer'>";
  link("base_link", p.m1, p.J1);
  link("front_left_wheel", 0, 0);
  link("front_right_wheel", 0, 0);
  link("rear_axle", 0, 0);
  link("hitch_link", 0, 0);
  link("trailer_link", p.m2, p.J2);
  link("trailer_axle", 0, 0);
  joint("front_left_steer_joint", "revolute", "base_link", "front_left_wheel", p.e_f, 0.8);
  joint("front_right_steer_joint", "revolute", "base_link", "front_right_wheel", p.e_f, -0.8);
  joint("rear_axle_joint", "fixed", "base_link", "rear_axle", -p.e_r, 0);
  joint(with_hitch ? "hitch_joint" : "tow_hitch", "revolute", "base_link", "hitch_link", -p.b, 0);
  joint("trailer_joint", "fixed", "hitch_link", "trailer_link", -p.l_c, 0);
  joint("trailer_axle_joint", "fixed", "trailer_link", "trailer_axle", -p.l_2, 0);
  u << "</robot>";
  return u.str();
}
}  // namespace

TEST(UrdfGeometry, SameNumbersAsTheParameterPath) {
  for (const CarTrailerParams& p : {CarTrailerParams::table1(), CarTrailerParams::table2()}) {
    CarTrailerParams tyres;
    tyres.C_F = p.C_F;
    tyres.C_R = p.C_R;
    tyres.C_T = p.C_T;
    const CarTrailerParams q = geometryFromUrdf(urdfFor(p), tyres);
    EXPECT_DOUBLE_EQ(q.m1, p.m1);
    EXPECT_DOUBLE_EQ(q.m2, p.m2);
    EXPECT_DOUBLE_EQ(q.J1, p.J1);
    EXPECT_DOUBLE_EQ(q.J2, p.J2);
    EXPECT_DOUBLE_EQ(q.e_f, p.e_f);
    EXPECT_DOUBLE_EQ(q.e_r, p.e_r);
    EXPECT_DOUBLE_EQ(q.b, p.b);
    EXPECT_DOUBLE_EQ(q.l_c, p.l_c);
    EXPECT_DOUBLE_EQ(q.l_2, p.l_2);
    EXPECT_DOUBLE_EQ(q.C_T, p.C_T);
  }
}

TEST(UrdfGeometry, MissingJointIsNamed) {
  try {
    geometryFromUrdf(urdfFor(CarTrailerParams::table1(), false), CarTrailerParams::table1());
    FAIL() << "missing hitch accepted";
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "urdf:hitch_joint");
    EXPECT_NE(std::string(e.what()).find("hitch_joint"), std::string::npos);
  }
  EXPECT_THROW(geometryFromUrdf("<robot", CarTrailerParams::table1()), sim_core::ParamError);
}
