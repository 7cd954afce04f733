// The generated URDF as the plant reads it back (urdfdom, trailer_dynamics::geometryFromUrdf)
// against the vehicle YAML (sim_core::loadParamFile) and against the structure of
// doc/architecture.md, section "URDF structure".
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "sim_core/param_file.h"
#include "sim_core/param_map.h"
#include "trailer_dynamics/urdf_geometry.h"
#include "trailer_model/car_trailer_params.h"

namespace {

using trailer_model::CarTrailerParams;

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Vehicle {
  std::string urdf;  // file in urdf/
  std::string yaml;  // file in trailer_dynamics/config/
};

void PrintTo(const Vehicle& v, std::ostream* os) { *os << v.urdf; }

class UrdfModel : public ::testing::TestWithParam<Vehicle> {
 protected:
  void SetUp() override {
    xml_ = readFile(std::string(URDF_DIR) + "/" + GetParam().urdf);
    ASSERT_FALSE(xml_.empty()) << GetParam().urdf;
    model_ = urdf::parseURDF(xml_);
    ASSERT_TRUE(model_) << GetParam().urdf << " does not parse";
    yaml_ = trailer_model::carTrailerParamsFromMap(
        sim_core::loadParamFile(std::string(DYNAMICS_CONFIG_DIR) + "/" + GetParam().yaml));
  }

  urdf::JointConstSharedPtr joint(const std::string& name) const {
    urdf::JointConstSharedPtr j = model_->getJoint(name);
    EXPECT_TRUE(j) << "no joint " << name;
    return j;
  }

  // Checks type, parent, child and the origin (x, y, 0) with no rotation.
  void expectJoint(const std::string& name, int type, const std::string& parent,
                   const std::string& child, double x, double y) const {
    urdf::JointConstSharedPtr j = joint(name);
    if (!j) return;
    EXPECT_EQ(j->type, type) << name;
    EXPECT_EQ(j->parent_link_name, parent) << name;
    EXPECT_EQ(j->child_link_name, child) << name;
    const urdf::Pose& o = j->parent_to_joint_origin_transform;
    EXPECT_EQ(o.position.x, x) << name;
    EXPECT_EQ(o.position.y, y) << name;
    EXPECT_EQ(o.position.z, 0.0) << name;
    EXPECT_EQ(o.rotation.w, 1.0) << name;
    if (type == urdf::Joint::REVOLUTE) {
      EXPECT_EQ(j->axis.x, 0.0) << name;
      EXPECT_EQ(j->axis.y, 0.0) << name;
      EXPECT_EQ(j->axis.z, 1.0) << name;
      ASSERT_TRUE(j->limits) << name;
      EXPECT_LT(j->limits->lower, 0.0) << name;
      EXPECT_EQ(j->limits->lower, -j->limits->upper) << name;
    }
  }

  std::string xml_;
  urdf::ModelInterfaceSharedPtr model_;
  CarTrailerParams yaml_;
};

TEST_P(UrdfModel, LinksAreExactlyTheArchitectureOnes) {
  std::set<std::string> links;
  for (const auto& kv : model_->links_) links.insert(kv.first);
  const std::set<std::string> expected = {"base_link",   "front_left_wheel", "front_right_wheel",
                                          "rear_axle",   "hitch_link",       "trailer_link",
                                          "trailer_axle"};
  EXPECT_EQ(links, expected);
  ASSERT_TRUE(model_->getRoot());
  EXPECT_EQ(model_->getRoot()->name, "base_link");
}

TEST_P(UrdfModel, JointsFollowTheArchitecture) {
  EXPECT_EQ(model_->joints_.size(), 6u);  // 7 links in a tree
  const double e_f = yaml_.e_f, e_r = yaml_.e_r, b = yaml_.b, l_c = yaml_.l_c, l_2 = yaml_.l_2;
  const urdf::JointConstSharedPtr left = joint("front_left_steer_joint");
  ASSERT_TRUE(left);
  const double half_track = left->parent_to_joint_origin_transform.position.y;
  EXPECT_GT(half_track, 0.0) << "front_left_steer_joint must sit at +y (left)";
  expectJoint("front_left_steer_joint", urdf::Joint::REVOLUTE, "base_link", "front_left_wheel", e_f,
              half_track);
  expectJoint("front_right_steer_joint", urdf::Joint::REVOLUTE, "base_link", "front_right_wheel",
              e_f, -half_track);
  expectJoint("rear_axle_joint", urdf::Joint::FIXED, "base_link", "rear_axle", -e_r, 0.0);
  expectJoint("hitch_joint", urdf::Joint::REVOLUTE, "base_link", "hitch_link", -b, 0.0);
  expectJoint("trailer_joint", urdf::Joint::FIXED, "hitch_link", "trailer_link", -l_c, 0.0);
  expectJoint("trailer_axle_joint", urdf::Joint::FIXED, "trailer_link", "trailer_axle", -l_2, 0.0);
}

TEST_P(UrdfModel, InertialsAreThePapersAtTheCentresOfGravity) {
  const urdf::LinkConstSharedPtr car = model_->getLink("base_link");
  const urdf::LinkConstSharedPtr trailer = model_->getLink("trailer_link");
  ASSERT_TRUE(car && car->inertial);
  ASSERT_TRUE(trailer && trailer->inertial);
  EXPECT_EQ(car->inertial->mass, yaml_.m1);
  EXPECT_EQ(car->inertial->izz, yaml_.J1);
  EXPECT_EQ(trailer->inertial->mass, yaml_.m2);
  EXPECT_EQ(trailer->inertial->izz, yaml_.J2);
  for (const urdf::LinkConstSharedPtr& l : {car, trailer}) {
    const urdf::Inertial& in = *l->inertial;
    EXPECT_EQ(in.origin.position.x, 0.0) << l->name << ": the inertial sits at C1 / C2";
    EXPECT_EQ(in.origin.position.y, 0.0) << l->name;
    EXPECT_EQ(in.ixy, 0.0) << l->name;
    EXPECT_EQ(in.ixz, 0.0) << l->name;
    EXPECT_EQ(in.iyz, 0.0) << l->name;
    // Thin plate in the ground plane: ixx + iyy = izz (a valid inertia tensor).
    EXPECT_GT(in.ixx, 0.0) << l->name;
    EXPECT_GT(in.iyy, 0.0) << l->name;
    EXPECT_NEAR(in.ixx + in.iyy, in.izz, 1e-8 * in.izz) << l->name;
  }
  // Only the two bodies carry mass.
  for (const auto& kv : model_->links_) {
    if (kv.first != "base_link" && kv.first != "trailer_link") {
      EXPECT_FALSE(kv.second->inertial) << kv.first << " should be massless";
    }
  }
}

TEST_P(UrdfModel, EveryLinkHasAVisual) {
  for (const auto& kv : model_->links_) EXPECT_FALSE(kv.second->visual_array.empty()) << kv.first;
  ASSERT_TRUE(model_->getMaterial("car_red"));
  ASSERT_TRUE(model_->getMaterial("trailer_blue"));
}

// The plant's URDF path (geometryFromUrdf) gives bit-identical parameters to the YAML path.
TEST_P(UrdfModel, GeometryFromUrdfEqualsTheYamlPath) {
  CarTrailerParams tyres;  // only C_F, C_R, C_T are taken from here
  tyres.C_F = yaml_.C_F;
  tyres.C_R = yaml_.C_R;
  tyres.C_T = yaml_.C_T;
  const CarTrailerParams p = trailer_dynamics::geometryFromUrdf(xml_, tyres);
  EXPECT_EQ(p.m1, yaml_.m1);
  EXPECT_EQ(p.m2, yaml_.m2);
  EXPECT_EQ(p.J1, yaml_.J1);
  EXPECT_EQ(p.J2, yaml_.J2);
  EXPECT_EQ(p.e_f, yaml_.e_f);
  EXPECT_EQ(p.e_r, yaml_.e_r);
  EXPECT_EQ(p.b, yaml_.b);
  EXPECT_EQ(p.l_c, yaml_.l_c);
  EXPECT_EQ(p.l_2, yaml_.l_2);
  EXPECT_EQ(p.C_F, yaml_.C_F);
  EXPECT_EQ(p.C_R, yaml_.C_R);
  EXPECT_EQ(p.C_T, yaml_.C_T);
}

// A URDF missing one of the required joints or links is an error naming it.
TEST_P(UrdfModel, MissingJointOrLinkIsNamed) {
  for (const std::string name : {"front_left_steer_joint", "rear_axle_joint", "hitch_joint",
                                 "trailer_joint", "trailer_axle_joint"}) {
    std::string broken = xml_;
    const std::string needle = "<joint name=\"" + name + "\"";
    const size_t at = broken.find(needle);
    ASSERT_NE(at, std::string::npos) << name;
    broken.replace(at, needle.size(), "<joint name=\"" + name + "_renamed\"");
    try {
      trailer_dynamics::geometryFromUrdf(broken, yaml_);
      ADD_FAILURE() << "no error for a URDF without " << name;
    } catch (const sim_core::ParamError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  // trailer_link without its <inertial>.
  std::string broken = xml_;
  const size_t link = broken.find("<link name=\"trailer_link\">");
  ASSERT_NE(link, std::string::npos);
  const size_t begin = broken.find("<inertial>", link);
  const size_t end = broken.find("</inertial>", begin);
  ASSERT_NE(end, std::string::npos);
  broken.erase(begin, end + std::string("</inertial>").size() - begin);
  try {
    trailer_dynamics::geometryFromUrdf(broken, yaml_);
    ADD_FAILURE() << "no error for trailer_link without <inertial>";
  } catch (const sim_core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("trailer_link"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(BothVehicles, UrdfModel,
                         ::testing::Values(Vehicle{"car_trailer_full.urdf",
                                                   "car_trailer_full.yaml"},
                                           Vehicle{"rig_1to10.urdf", "rig_1to10.yaml"}));

// Independent of the generator and of the YAML: the paper's Table 1 and Table 2.
TEST(UrdfModelPaper, Table1AndTable2) {
  const CarTrailerParams tyres;
  const CarTrailerParams full = trailer_dynamics::geometryFromUrdf(
      readFile(std::string(URDF_DIR) + "/car_trailer_full.urdf"), tyres);
  EXPECT_EQ(full.m1, 1300.0);
  EXPECT_EQ(full.m2, 400.0);
  EXPECT_EQ(full.J1, 1500.0);
  EXPECT_EQ(full.J2, 160.0);
  EXPECT_EQ(full.e_f, 1.4);
  EXPECT_EQ(full.e_r, 1.6);
  EXPECT_EQ(full.b, 1.8);
  EXPECT_EQ(full.l_c, 0.7);
  EXPECT_EQ(full.l_2, 1.3);
  const CarTrailerParams rig = trailer_dynamics::geometryFromUrdf(
      readFile(std::string(URDF_DIR) + "/rig_1to10.urdf"), tyres);
  EXPECT_EQ(rig.m1, 0.92);
  EXPECT_EQ(rig.m2, 0.4);
  EXPECT_EQ(rig.J1, 0.009);
  EXPECT_EQ(rig.J2, 0.0013);
  EXPECT_EQ(rig.e_f, 0.1);
  EXPECT_EQ(rig.e_r, 0.14);
  EXPECT_EQ(rig.b, 0.19);
  EXPECT_EQ(rig.l_c, 0.2);
  EXPECT_EQ(rig.l_2, 0.02);
}

}  // namespace
