// rosrun delay_stability dde_stability COMMAND ...: delay-stability analysis of a system file.
// No ROS master needed. See delay_stability/dde_stability_cli.h.
#include <iostream>

#include "delay_stability/dde_stability_cli.h"

int main(int argc, char** argv) {
  return delay_stability::runDdeStability(argc, argv, std::cout, std::cerr);
}
