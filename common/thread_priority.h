#pragma once
// Real-time scheduling of the calling thread: SCHED_FIFO priority and CPU pinning, for the
// controller's loop and helper threads (controller/realtime.h) and burrow-sim's real-time pacing
// thread. Without the rights (no root, CAP_SYS_NICE or LimitRTPRIO) a setting fails with a message
// the caller prints as a warning: a developer machine or CI runs the same binaries unprivileged.

#include <string>

namespace burrow::common {

// Puts the calling thread on SCHED_FIFO at `priority` (nothing for <= 0); "" on success, else why
// not (the thread keeps its scheduling).
std::string SetThreadFifoPriority(int priority);

// "" if a thread of this process may run SCHED_FIFO at `priority` (or `priority` <= 0), else what
// SetThreadFifoPriority would say. Tries it on a short-lived thread; the caller is untouched.
std::string CheckFifoPriorityAllowed(int priority);

// Pins the calling thread to CPU `cpu` (nothing for < 0); "" on success, else why not, naming the
// thread as `subject` ("the control loop").
std::string PinThreadToCpu(int cpu, const std::string& subject);

}  // namespace burrow::common
