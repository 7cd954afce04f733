// No ROS include of its own: it comes through fixture_bad_include/stamp.h.
#include "fixture_bad_include/stamp.h"

double fixtureSeconds(const ros::Time& t) { return t.toSec(); }
