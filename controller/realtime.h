#pragma once
// Real-time settings of the control thread, applied once before the loop: SCHED_FIFO priority,
// CPU affinity, mlockall. A setting the process lacks the rights for is a warning, not a failure
// (a developer machine or CI runs the same binary unprivileged); each warning says why.

#include <string>
#include <vector>

#include "controller/deploy_config.h"

namespace burrow::controller {

// Applies `config` to the calling thread; returns one message per setting that failed.
std::vector<std::string> ApplyRealtimeSettings(const RealtimeConfig& config);

// Puts the calling thread on SCHED_FIFO at `priority` (nothing for <= 0); "" on success, else why
// not. Part of ApplyRealtimeSettings, and used alone for the loop's helper threads.
std::string SetThreadFifoPriority(int priority);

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
