#include "common/thread_priority.h"

#include <cerrno>
#include <cstring>

#include <thread>

#include <pthread.h>
#include <sched.h>

namespace burrow::common {

std::string SetThreadFifoPriority(int priority) {
  if (priority <= 0) return "";
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error == 0) return "";
  return "cannot set SCHED_FIFO priority " + std::to_string(priority) + " (" + std::strerror(error) +
         "): running with normal scheduling; raise LimitRTPRIO";
}

std::string CheckFifoPriorityAllowed(int priority) {
  if (priority <= 0) return "";
  std::string message;
  std::thread([&] { message = SetThreadFifoPriority(priority); }).join();
  return message;
}

std::string PinThreadToCpu(int cpu, const std::string& subject) {
  if (cpu < 0) return "";
  cpu_set_t set;
  CPU_ZERO(&set);
  if (cpu < CPU_SETSIZE) CPU_SET(cpu, &set);
  const int error = cpu < CPU_SETSIZE ? pthread_setaffinity_np(pthread_self(), sizeof set, &set) : EINVAL;
  if (error == 0) return "";
  return "cannot pin " + subject + " to CPU " + std::to_string(cpu) + " (" + std::strerror(error) + ")";
}

}  // namespace burrow::common
