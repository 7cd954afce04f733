// ROS by design (the _ros library): it may include and link roscpp.
#include <ros/time.h>

double fixtureGain(double x);
double fixtureStampedGain(const ros::Time& t) { return fixtureGain(t.toSec()); }
