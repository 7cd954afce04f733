// The rig link's crc32 lives in rig_rt's portable library (one implementation for the driver and
// the rig side); rig_driver code keeps using it under its own namespace.
#pragma once

#include "rig_rt/crc32.h"

namespace rig_driver {
using namespace rig_rt;  // NOLINT(google-build-using-namespace)
}  // namespace rig_driver
