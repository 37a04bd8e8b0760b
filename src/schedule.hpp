#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace hybridsph {

/// The simulated times k × interval (k counted from `count`) at which something is due: the
/// snapshots (from k = 0) and the checkpoints (from k = 1). Counting k, rather than adding the
/// interval to a running time, keeps the next due time ahead of the present one however small
/// the interval is against the time's rounding step. Without an interval (0) only k = 0 is due
/// (the first snapshot; the last one is the loop's own).
class Schedule {
 public:
  Schedule() = default;
  Schedule(double interval, std::int64_t count) : interval_(interval), count_(count) {}

  /// The simulated time of the next due entry (infinity: none).
  double next() const {
    if (interval_ > 0) return static_cast<double>(count_) * interval_;
    return count_ == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  }
  bool due(double time, double tolerance) const { return time + tolerance >= next(); }

  /// Passes every entry up to time + tolerance: the next one lies beyond it. The count jumps
  /// there at once (the read case bounds time.end / interval by 1e12, so it stays exact).
  void pass(double time, double tolerance) {
    if (!(interval_ > 0)) {
      count_ = std::max<std::int64_t>(count_, 1);
      return;
    }
    const double reached = std::floor((time + tolerance) / interval_);
    if (reached >= static_cast<double>(count_)) count_ = static_cast<std::int64_t>(reached);
    while (next() <= time + tolerance) ++count_;  // at most a step or two past the estimate
  }

  /// k of the next due entry (what a checkpoint stores).
  std::int64_t count() const { return count_; }

  /// The count of a checkpoint that stored only the next due time (written before counts).
  static std::int64_t count_of(double next_time, double interval) {
    if (!(interval > 0)) return next_time == 0.0 ? 0 : 1;
    return std::llround(next_time / interval);
  }

 private:
  double interval_ = 0.0;
  std::int64_t count_ = 0;
};

}  // namespace hybridsph
