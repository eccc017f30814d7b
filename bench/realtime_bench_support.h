#pragma once
// What the real-time benchmarks against burrow-sim (controller_bench, sim_realtime_bench) share:
// the flags for the run's length and scheduling, the shipped scenarios made runnable from /tmp and
// the load average they report. Bench code only: no test depends on it.

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace burrow::bench {

// --seconds S, --sim-fifo P, --sim-cpu N (burrow-sim --fifo-priority P --cpu N) and --dds-fifo P
// (this process's Cyclone receive threads). The length and the DDS default differ per bench.
struct RealtimeFlags {
  RealtimeFlags(double default_seconds, int default_dds_fifo)
      : seconds(default_seconds), dds_fifo(default_dds_fifo) {}
  double seconds;
  int sim_fifo = 0;
  int sim_cpu = -1;
  int dds_fifo;
};

// Reads `value` into `flags` if `flag` is one of RealtimeFlags'; false if it is not.
inline bool ParseRealtimeFlag(const std::string& flag, const char* value, RealtimeFlags* flags) {
  if (flag == "--seconds")
    flags->seconds = std::atof(value);
  else if (flag == "--sim-fifo")
    flags->sim_fifo = std::atoi(value);
  else if (flag == "--sim-cpu")
    flags->sim_cpu = std::atoi(value);
  else if (flag == "--dds-fifo")
    flags->dds_fifo = std::atoi(value);
  else
    return false;
  return true;
}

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

}  // namespace burrow::bench
