// The one thread pool of the analysis tools: an exception-safe parallel-for with progress, and a
// progress/ETA line for stderr.
#pragma once

#include <chrono>
#include <functional>
#include <ostream>
#include <string>

namespace delay_stability {

// Progress of a long computation: `done` of `total` units so far.
using ProgressFn = std::function<void(long done, long total)>;

// Runs body(i) for every i in [0, n) on max(1, min(threads, n)) threads, the calling thread being
// one of them; items are handed out in index order. After each item the done count advances by
// `units_per_item` and progress(done, n * units_per_item) is called, serialised (never two calls
// at once). The first exception a body throws stops the hand-out of further items; it is
// rethrown in the caller once every thread has finished its current item.
void parallelFor(long n, int threads, const std::function<void(long)>& body,
                 const ProgressFn& progress = nullptr, long units_per_item = 1);

// A ProgressFn that writes "<what>: <done>/<total> <unit> (<pct>%), elapsed <s> s, ETA <s> s" to
// `out`, at most once per `interval` (and always at the end).
class ProgressEta {
 public:
  ProgressEta(std::ostream& out, std::string what, std::string unit,
              std::chrono::milliseconds interval = std::chrono::milliseconds(1000));
  void operator()(long done, long total);

 private:
  std::ostream& out_;
  std::string what_, unit_;
  std::chrono::milliseconds interval_;
  std::chrono::steady_clock::time_point t0_, last_;
};

}  // namespace delay_stability
