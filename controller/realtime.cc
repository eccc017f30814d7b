#include "controller/realtime.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <sys/mman.h>

#include "common/thread_priority.h"

namespace burrow::controller {

std::vector<std::string> ApplyRealtimeSettings(const RealtimeConfig& config) {
  std::vector<std::string> warnings;
  if (config.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warnings.push_back(std::string("mlockall failed (") + std::strerror(errno) +
                       "): memory may be paged out; raise LimitMEMLOCK or run with CAP_IPC_LOCK");
  }
  const std::string pin = common::PinThreadToCpu(config.cpu, "the control loop");
  if (!pin.empty()) warnings.push_back(pin);
  const std::string fifo = common::SetThreadFifoPriority(config.sched_fifo_priority);
  if (!fifo.empty()) warnings.push_back(fifo);
  return warnings;
}

void TimingHistogram::Add(double us) {
  const int bin = std::min(kBins - 1, std::max(0, static_cast<int>(us / kBinUs)));
  ++bins_[bin];
  ++count_;
  max_us_ = std::max(max_us_, us);
}

double TimingHistogram::Quantile(double p) const {
  if (count_ == 0) return 0.0;
  const auto target = static_cast<unsigned long>(std::max(1.0, p * static_cast<double>(count_)));
  unsigned long seen = 0;
  for (int bin = 0; bin < kBins; ++bin) {
    seen += bins_[bin];
    if (seen >= target) return (bin + 1) * kBinUs;  // the bin's upper edge
  }
  return max_us_;
}

}  // namespace burrow::controller
