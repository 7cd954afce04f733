// Batches of closed-loop runs (no ROS): gain sweeps over a grid, Monte Carlo over perturbed
// vehicle parameters, contiguous shards of either, their CSV and sidecar metadata, and the
// merge of shards back into the unsharded result. The trailer_batch tool is a thin command
// line over these functions (trailer_batch_cli.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim_core/json.h"
#include "trailer_control/closed_loop.h"
#include "trailer_control/run_metrics.h"
#include "trailer_control/trailer_stability.h"

namespace trailer_control {

// ---- the points ----

// Names a sweep may vary: PY, Ppsi1, Ppsi2, speed, delay, filter, sample.
const std::vector<std::string>& sweepVariableNames();
bool isSweepVariable(const std::string& name);
// Writes the named quantity into both maps as sim.launch's argument of the same meaning does
// (PY -> controller P_Y, ..., speed -> plant and controller V, delay -> tau, filter -> T_f,
// sample -> T_s). Throws ParamError(name) for a name that is not a sweep variable.
void setVariable(LoopParamMaps& maps, const std::string& name, double value);

struct SweepAxis {
  std::string name;  // one of sweepVariableNames()
  delay_stability::GridAxis axis;
};

// Rows in order: the first axis outermost. Row r -> one value per axis.
long sweepRows(const std::vector<SweepAxis>& axes);
std::vector<double> sweepValues(const std::vector<SweepAxis>& axes, long row);

// The K-th (1..N) of N contiguous blocks of `rows` rows: [begin, end) with
// begin = floor((K - 1) rows / N), end = floor(K rows / N). Throws std::invalid_argument.
struct RowRange {
  long begin = 0, end = 0;
};
RowRange shardRange(long rows, int K, int N);

// Monte Carlo: relative perturbations of vehicle keys (carTrailerParamKeys()).
struct Perturbation {
  std::string key;
  double rel = 0.0;  // uniform: half-width; normal: standard deviation, relative to nominal
};
enum class Distribution { kUniform, kNormal };
const char* toString(Distribution d);
bool isVehicleKey(const std::string& key);

// Sample i of a seeded Monte Carlo: depends only on (seed, i). The generator is a
// std::mt19937_64 seeded with splitmix64(splitmix64(seed) + i); uniform u in [-1, 1) from 53
// bits, normal by Box-Muller; the keys are drawn in the order given. A draw that makes the
// (positive) key <= 0 is drawn again and counted in `redraws`.
struct McSample {
  std::vector<double> values;  // perturbed values, in the order of `perturbations`
  long redraws = 0;
};
McSample drawSample(std::uint64_t seed, long i, const std::vector<Perturbation>& perturbations,
                    const std::vector<double>& nominal, Distribution dist);
std::uint64_t splitmix64(std::uint64_t x);

// Wilson score interval of k successes in n trials at 95 % (z = 1.959963984540054).
struct Interval {
  double low = 0.0, high = 0.0;
};
Interval wilson95(long k, long n);

// ---- one run ----

struct PointResult {
  RunMetrics metrics;
  double max_re = RunMetrics::kNone;  // linear theory, same point [1/s]
  bool linear_stable = false;         // max_re < 0 and no unstable root
};

// Validates the maps (ParamError naming the key), runs the closed loop with the early-stop
// options and computes the linear theory of the same point (vehicle, V, gains, tau, T_f, T_s).
PointResult evaluatePoint(const LoopParamMaps& maps, const EarlyStopOptions& early_stop);

// ---- CSV ----

// The metric columns after the varied names (sweep) or the perturbed keys (montecarlo).
const std::vector<std::string>& metricColumns();
std::string formatNumber(double v);             // %.10g; empty when not finite
std::string metricCells(const PointResult& r);  // the metric columns, comma-separated

// ---- a batch: definition, rows, shards, sidecar ----

struct BatchDefinition {
  std::string command;  // "sweep" | "montecarlo"
  LoopParamMaps base;   // every run starts from these (files + fixed flags)
  EarlyStopOptions early_stop;
  std::vector<SweepAxis> axes;              // sweep
  std::vector<Perturbation> perturbations;  // montecarlo
  Distribution dist = Distribution::kUniform;
  std::uint64_t seed = 0;
  long runs = 0;

  long rows() const;
  std::string header() const;  // the CSV header line (no newline)
  // The definition as JSON (grid or sampling: the sidecar's "definition") and a hash of every
  // parameter of it (FNV-1a 64 over a canonical text of both maps, the early-stop options and
  // the definition), 16 hex.
  sim_core::json::Json definition() const;
  std::string parameterHash() const;
};

struct RowResult {
  std::string line;  // the CSV line (no newline)
  PointResult point;
  long redraws = 0;
};

struct BatchProgress {
  std::function<void(long done, long total)> callback;  // serialised; from the worker threads
};

// Rows [range.begin, range.end) of the batch, on `threads` worker threads (>= 1); each row is
// independent of the others and of the thread count. The first exception of a worker is
// rethrown after all have stopped.
std::vector<RowResult> runRows(const BatchDefinition& def, RowRange range, int threads,
                               const BatchProgress& progress = {});

// The sidecar FILE.csv.meta.json: format, command, definition, parameter hash, header, rows,
// shard K/N and its row range, git revision. Deterministic (no time stamps), so the sidecar of
// a merge equals that of the unsharded run.
std::string metaJson(const BatchDefinition& def, int K, int N, RowRange range,
                     const std::string& git_revision);

// The revision of the source tree the tool was built from (baked in at build time).
std::string gitRevision();

// ---- merge ----

struct ShardFile {
  std::string csv_path;  // its sidecar is csv_path + ".meta.json"
};

// Reads the shards and their sidecars, checks that they belong together (same format,
// command, definition, parameter hash, header, N, rows, revision), that every K of 1..N is
// there exactly once and that each has the rows of its range. Returns the merged CSV text and
// the merged sidecar text (K = N = 1). Throws std::runtime_error naming the files at fault.
struct Merged {
  std::string csv, meta;
  long rows = 0;
};
Merged mergeShards(const std::vector<std::string>& csv_paths);

// Reads a whole file (std::runtime_error naming it when it cannot be read).
std::string readFile(const std::string& path);
// Writes a whole file through a temporary in the same directory, then renames it.
void writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace trailer_control
