#pragma once
// What the real-time benchmarks against burrow-sim (controller_bench, sim_realtime_bench) share:
// the shipped scenarios made runnable from /tmp, the load average they report, and creating the
// domain's first DDS participant from a SCHED_FIFO thread. Bench code only: no test depends on it.

#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>

#include "common/thread_priority.h"

namespace burrow::bench {

// config/scenarios/<world>.yaml as text with its robot description by absolute path, so the bench
// can write it anywhere; with `camera` false the simulated D435 is disabled.
inline std::string ShippedScenarioText(const std::string& world, bool camera) {
  std::ifstream in(std::string(BURROW_SOURCE_DIR "/config/scenarios/") + world + ".yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string robot = "../robots/go2/robot.yaml";
  s.replace(s.find(robot), robot.size(), BURROW_SOURCE_DIR "/config/robots/go2/robot.yaml");
  const std::string section = "camera:\n";
  if (!camera) s.replace(s.find(section), section.size(), section + "  enabled: false\n");
  return s;
}

// The 1-minute load average (/proc/loadavg), printed beside every number.
inline double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double one = 0.0;
  in >> one;
  return one;
}

// Runs `create` on a thread at SCHED_FIFO `priority` (0: normal scheduling) and waits for it. The
// first participant of a DDS domain starts Cyclone's threads, which inherit their creator's
// scheduling, so this is how a bench raises its receive thread.
inline void CreateAtFifoPriority(int priority, const char* bench, const std::function<void()>& create) {
  std::thread([&] {
    const std::string warning = common::SetThreadFifoPriority(priority);
    if (!warning.empty()) std::printf("%s: WARNING: DDS threads: %s\n", bench, warning.c_str());
    create();
  }).join();
}

}  // namespace burrow::bench
