// Pulls a ROS header into every source that includes it.
#pragma once

#include <ros/time.h>

double fixtureSeconds(const ros::Time& t);
