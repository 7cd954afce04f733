// rosrun vsc_delay vsc_stability COMMAND ... (see vsc_delay/vsc_stability_cli.h)
#include <iostream>

#include "vsc_delay/vsc_stability_cli.h"

int main(int argc, char** argv) {
  return vsc_delay::runVscStability(argc, argv, std::cout, std::cerr);
}
