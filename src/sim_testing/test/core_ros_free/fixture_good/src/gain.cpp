// ROS-free: the standard library only.
#include <cmath>

double fixtureGain(double x) { return std::tanh(x); }
