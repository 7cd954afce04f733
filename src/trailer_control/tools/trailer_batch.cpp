// trailer_batch: closed-loop gain sweeps, Monte Carlo, shards, merge and Slurm submission
// (see include/trailer_control/trailer_batch_cli.h and doc/batch.md).
#include <iostream>

#include "trailer_control/trailer_batch_cli.h"

int main(int argc, char** argv) {
  return trailer_control::runTrailerBatch(argc, argv, std::cout, std::cerr);
}
