// Geometry and inertia of the car-trailer read back from its URDF through urdfdom, so that
// rviz and the simulation share one description. Link and joint names: doc/architecture.md.
#pragma once

#include <string>

#include "trailer_model/car_trailer_params.h"

namespace trailer_dynamics {

// Fills m1, J1, m2, J2, e_f, e_r, b, l_c, l_2 from the URDF text and the tyre stiffnesses from
// `tyres` (C_F, C_R, C_T). Throws ParamError naming a missing link or joint, or a value out of
// range (key "urdf:<name>").
trailer_model::CarTrailerParams geometryFromUrdf(const std::string& urdf_xml,
                                                 const trailer_model::CarTrailerParams& tyres);

}  // namespace trailer_dynamics
