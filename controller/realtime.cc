#include "controller/realtime.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace burrow::controller {

std::vector<std::string> ApplyRealtimeSettings(const RealtimeConfig& config) {
  std::vector<std::string> warnings;
  if (config.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warnings.push_back(std::string("mlockall failed (") + std::strerror(errno) +
                       "): memory may be paged out; raise LimitMEMLOCK or run with CAP_IPC_LOCK");
  }
  if (config.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config.cpu, &set);
    const int error = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (error != 0) {
      warnings.push_back("cannot pin the control loop to CPU " + std::to_string(config.cpu) + " (" +
                         std::strerror(error) + ")");
    }
  }
  const std::string fifo = SetThreadFifoPriority(config.sched_fifo_priority);
  if (!fifo.empty()) warnings.push_back(fifo);
  return warnings;
}

std::string SetThreadFifoPriority(int priority) {
  if (priority <= 0) return "";
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error == 0) return "";
  return "cannot set SCHED_FIFO priority " + std::to_string(priority) + " (" + std::strerror(error) +
         "): running with normal scheduling; raise LimitRTPRIO";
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
