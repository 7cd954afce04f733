#include "delay_stability/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <iomanip>
#include <mutex>
#include <thread>
#include <vector>

namespace delay_stability {

void parallelFor(long n, int threads, const std::function<void(long)>& body,
                 const ProgressFn& progress, long units_per_item) {
  if (n <= 0) return;
  const long total = n * units_per_item;
  std::atomic<long> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first;
  std::mutex mutex;
  auto work = [&] {
    while (!failed) {
      const long i = next++;
      if (i >= n) break;
      try {
        body(i);
        const long d = done += units_per_item;
        if (progress) {
          std::lock_guard<std::mutex> lock(mutex);
          progress(d, total);
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!first) first = std::current_exception();
        failed = true;
      }
    }
  };
  const long t = std::max(1L, std::min<long>(threads, n));
  std::vector<std::thread> pool;
  for (long k = 1; k < t; ++k) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  if (first) std::rethrow_exception(first);
}

ProgressEta::ProgressEta(std::ostream& out, std::string what, std::string unit,
                         std::chrono::milliseconds interval)
    : out_(out),
      what_(std::move(what)),
      unit_(std::move(unit)),
      interval_(interval),
      t0_(std::chrono::steady_clock::now()),
      last_(t0_) {}

void ProgressEta::operator()(long done, long total) {
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_ < interval_) return;
  last_ = now;
  const double el = std::chrono::duration<double>(now - t0_).count();
  const double eta = done > 0 ? el * static_cast<double>(total - done) / done : 0.0;
  out_ << what_ << ": " << done << "/" << total << " " << unit_ << " (" << std::fixed
       << std::setprecision(1) << 100.0 * done / std::max(1L, total) << "%), elapsed " << el
       << " s, ETA " << eta << " s\n"
       << std::defaultfloat << std::flush;
}

}  // namespace delay_stability
