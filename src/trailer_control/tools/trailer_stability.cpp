// rosrun trailer_control trailer_stability: stability analysis of the controlled reversing
// car-trailer (roots, optimize, chart). No ROS master needed. See trailer_stability_cli.h.
#include <iostream>

#include "trailer_control/trailer_stability_cli.h"

int main(int argc, char** argv) {
  return trailer_control::runTrailerStability(argc, argv, std::cout, std::cerr);
}
