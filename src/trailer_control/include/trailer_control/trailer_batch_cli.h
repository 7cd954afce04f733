// The trailer_batch command-line tool (tools/trailer_batch.cpp is its main; the gtests call it
// in-process). Commands (doc/batch.md of this package has the CSV columns, JSON fields and the
// early-stop rules):
//
//   trailer_batch sweep --params F --speed V --gains PY,Ppsi1,Ppsi2 --vary NAME=A:B:N
//                       [--vary NAME=A:B:N ...] [--delay TAU] [--filter T_f] [--sample T_s]
//                       [--scenario FILE] [--psi2-0 RAD] [--duration S] [--dt H] [--threads T]
//                       [--shard K/N] [--no-early-stop] --out FILE.csv [--png P] [--json]
//   trailer_batch montecarlo --params F --speed V --gains ... --runs N --seed S
//                       --perturb KEY=REL[,KEY=REL...] [--dist uniform|normal] [... as sweep]
//                       [--shard K/N] --out FILE.csv [--json]
//   trailer_batch merge --out FILE.csv SHARD.csv...
//   trailer_batch submit --scheduler slurm --shards N [--partition P] [--time T] [--wait]
//                       --out DIR sweep|montecarlo ARGS-without---out
//
// Exit status 0 on success, 2 on bad input (the message names the flag and what is allowed),
// 1 on other failures. Progress and ETA on `err`; --json prints one JSON object on `out`.
//
// The command functions below take parsed options, separately from the argument parsing.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "trailer_control/batch.h"

namespace trailer_control {

struct BatchRunOptions {
  BatchDefinition def;
  int threads = 2;
  int K = 1, N = 1;  // --shard K/N
  std::string out;   // FILE.csv (its sidecar FILE.csv.meta.json)
  std::string png;   // sweep only
  bool json = false;
};
int batchRun(const BatchRunOptions& o, std::ostream& out, std::ostream& err);

struct MergeOptions {
  std::string out;
  std::vector<std::string> shards;
  bool json = false;
};
int batchMerge(const MergeOptions& o, std::ostream& out, std::ostream& err);

struct SubmitOptions {
  std::string scheduler = "slurm";
  int shards = 1;
  std::string partition, time_limit;  // empty: the cluster's defaults
  bool wait = false;
  bool json = false;
  std::string dir;                    // --out DIR
  std::vector<std::string> job_args;  // "sweep" | "montecarlo", then its flags (no --out)
  std::string self;                   // absolute path of trailer_batch
};
int batchSubmit(const SubmitOptions& o, std::ostream& out, std::ostream& err);

int runTrailerBatch(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace trailer_control
