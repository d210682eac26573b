// Per-call time samples reported as Google Benchmark counters.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace colav::bench {

using Clock = std::chrono::steady_clock;

[[nodiscard]] inline double microseconds(Clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

/// The calling thread's CPU time in microseconds: unlike steady_clock it does not count the
/// time the thread was preempted (the machine is shared), so it tells contention from work.
[[nodiscard]] inline double threadCpuMicroseconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

/// Durations of single calls, in microseconds.
class CallSamples {
 public:
  /// `prefix` starts the counters' names ("" for steady_clock times, "cpu_" for CPU times).
  explicit CallSamples(std::string prefix = "") : prefix_(std::move(prefix)) {}
  void reserve(size_t n) { us_.reserve(n); }
  void add(double us) { us_.push_back(us); }
  [[nodiscard]] size_t size() const { return us_.size(); }

  /// Sets the counters <prefix>p50_us, p99_us, max_us and mean_us (nearest-rank percentiles
  /// over every call of this run).
  void report(benchmark::State& state) {
    if (us_.empty()) return;
    std::sort(us_.begin(), us_.end());
    auto rank = [&](double p) {
      const size_t k = static_cast<size_t>(std::ceil(p * static_cast<double>(us_.size())));
      return us_[std::clamp<size_t>(k, 1, us_.size()) - 1];
    };
    state.counters[prefix_ + "p50_us"] = benchmark::Counter(rank(0.50));
    state.counters[prefix_ + "p99_us"] = benchmark::Counter(rank(0.99));
    state.counters[prefix_ + "max_us"] = benchmark::Counter(us_.back());
    state.counters[prefix_ + "mean_us"] = benchmark::Counter(
        std::accumulate(us_.begin(), us_.end(), 0.0) / static_cast<double>(us_.size()));
  }

 private:
  std::string prefix_;
  std::vector<double> us_;
};

/// A counter averaged over `n` events (0 when there were none).
[[nodiscard]] inline benchmark::Counter perEvent(double total, double n) {
  return benchmark::Counter(n > 0 ? total / n : 0.0);
}

}  // namespace colav::bench
