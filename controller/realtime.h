#pragma once
// Real-time settings of the control thread, applied once before the loop: SCHED_FIFO priority,
// CPU affinity, mlockall. A setting the process lacks the rights for is a warning, not a failure
// (a developer machine or CI runs the same binary unprivileged); each warning says why.

#include <string>
#include <vector>

#include "controller/deploy_config.h"

namespace burrow::controller {

// Applies `config` to the calling thread; returns one message per setting that failed. (The loop's
// helper threads take only the priority: common::SetThreadFifoPriority.)
std::vector<std::string> ApplyRealtimeSettings(const RealtimeConfig& config);

// A fixed-bin histogram of durations for loop timing. Add is real-time safe.
class TimingHistogram {
 public:
  // Bins of 10 us up to 10 ms; longer values land in the last bin.
  static constexpr int kBins = 1000;
  static constexpr double kBinUs = 10.0;

  void Add(double us);
  // The p-quantile (0..1) in us, to bin resolution; 0 when empty.
  double Quantile(double p) const;
  double max_us() const { return max_us_; }
  unsigned long count() const { return count_; }

 private:
  unsigned long bins_[kBins] = {};
  unsigned long count_ = 0;
  double max_us_ = 0.0;
};

}  // namespace burrow::controller
