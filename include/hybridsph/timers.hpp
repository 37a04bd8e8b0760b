// Timers per named section, accumulated over a run, reduced over ranks at the end: wall-clock
// seconds, and the calling thread's CPU seconds (CLOCK_THREAD_CPUTIME_ID), which on a shared
// machine measure a rank's own work rather than the time slices other processes took (MPI
// waits that busy-poll still count as CPU: a section with a collective inside includes them).
#pragma once

#include <mpi.h>

#include <ctime>

#include <string>
#include <utility>
#include <vector>

namespace hybridsph {

class Timers {
 public:
  /// Index of a section, created on first use (sections keep their first-use order).
  std::size_t section(const std::string& name) {
    for (std::size_t k = 0; k < names_.size(); ++k)
      if (names_[k] == name) return k;
    names_.push_back(name);
    seconds_.push_back(0.0);
    cpu_.push_back(0.0);
    return names_.size() - 1;
  }
  void add(std::size_t section, double seconds) { seconds_[section] += seconds; }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<double>& seconds() const { return seconds_; }
  const std::vector<double>& cpu_seconds() const { return cpu_; }

  /// This thread's CPU time [s].
  static double thread_cpu() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }

  /// Runs fn() and adds its wall and CPU time to `section`.
  template <class F>
  void time(std::size_t section, F&& fn) {
    const double t0 = MPI_Wtime(), c0 = thread_cpu();
    fn();
    seconds_[section] += MPI_Wtime() - t0;
    cpu_[section] += thread_cpu() - c0;
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> seconds_;
  std::vector<double> cpu_;
};

}  // namespace hybridsph
