#pragma once
// RunLog: every control cycle, written to a binary log per run by a logger thread.
//
// The loop pushes its CycleRecord into a lock-free ring (Push: no allocation, no locks, no I/O;
// a full ring drops the record and counts it). The logger thread drains the ring, converts each
// record to the packed LogRecord below and appends it to <directory>/burrow-<time>-<pid>.log,
// rotating at max_file_mb and deleting the oldest burrow-*.log beyond max_total_mb. Close()
// drains everything still queued, so a normal stop loses nothing.
//
// File format (docs/logging.md): a first line "burrow-log 1", a second line of JSON describing
// the run (policy, joint names in SDK order, control_hz, record_bytes, the field list), then
// LogRecords back to back, little-endian, no padding. tools/plot_log.py reads it.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/spsc_ring.h"
#include "controller/control_cycle.h"
#include "controller/deploy_config.h"

namespace burrow::controller {

// Every field is naturally aligned and the sizes add up without padding (checked below against
// kLogFields), so the struct is its own file layout without #pragma pack.
struct LogRecord {
  double time_s;         // loop clock, s
  std::uint32_t cycle;   // cycle counter since start
  std::uint8_t mode;     // controller::Mode
  std::uint8_t request;  // controller::Request of this cycle
  std::uint8_t request_accepted;
  std::uint8_t policy_status;    // policy::StepStatus
  std::uint32_t safety_flags;    // SafetyFlag bits
  float state_age_s;             // s
  float compute_us;              // time spent in the cycle, us
  float period_us;               // time since the previous cycle started, us
  float depth_age_s;             // age of the depth output in use, s; inf without depth
  float depth_valid_fraction;    // of its frame's region of interest
  float depth_compute_ms;        // its preprocessing + depth graphs, ms
  std::uint32_t depth_sequence;  // its camera sequence number; 0: none
  float q[12];                   // measured joint positions, SDK order, rad
  float dq[12];                  // measured joint velocities, rad/s
  float tau_est[12];             // estimated joint torques, N*m
  float imu_quaternion[4];       // w, x, y, z
  float imu_gyroscope[3];        // rad/s
  float imu_rpy[3];              // rad
  float foot_force[4];           // sensor units
  float velocity[3];             // command given to the policy: vx, vy (m/s), wz (rad/s)
  float action[12];              // policy order
  float q_target[12];            // SDK order, rad
  float kp[12];                  // N*m/rad
  float kd[12];                  // N*m*s/rad
  std::uint32_t observation_size;
  float observation[kLoggedObservation];
};

// LogRecord's layout for readers of the file (tools/plot_log.py): the header lists these, so a
// reader never hard-codes offsets. Type codes are numpy's: f8 double, f4 float, u4/u2/u1 unsigned.
struct LogField {
  const char* name;
  const char* type;
  int count;
  int bytes;  // of one element
};
inline constexpr LogField kLogFields[] = {
    {"time_s", "f8", 1, 8},
    {"cycle", "u4", 1, 4},
    {"mode", "u1", 1, 1},
    {"request", "u1", 1, 1},
    {"request_accepted", "u1", 1, 1},
    {"policy_status", "u1", 1, 1},
    {"safety_flags", "u4", 1, 4},
    {"state_age_s", "f4", 1, 4},
    {"compute_us", "f4", 1, 4},
    {"period_us", "f4", 1, 4},
    {"depth_age_s", "f4", 1, 4},
    {"depth_valid_fraction", "f4", 1, 4},
    {"depth_compute_ms", "f4", 1, 4},
    {"depth_sequence", "u4", 1, 4},
    {"q", "f4", 12, 4},
    {"dq", "f4", 12, 4},
    {"tau_est", "f4", 12, 4},
    {"imu_quaternion", "f4", 4, 4},
    {"imu_gyroscope", "f4", 3, 4},
    {"imu_rpy", "f4", 3, 4},
    {"foot_force", "f4", 4, 4},
    {"velocity", "f4", 3, 4},
    {"action", "f4", 12, 4},
    {"q_target", "f4", 12, 4},
    {"kp", "f4", 12, 4},
    {"kd", "f4", 12, 4},
    {"observation_size", "u4", 1, 4},
    {"observation", "f4", kLoggedObservation, 4},
};
constexpr int LogFieldBytes() {
  int total = 0;
  for (const LogField& f : kLogFields) total += f.count * f.bytes;
  return total;
}
static_assert(LogFieldBytes() == sizeof(LogRecord), "kLogFields must describe LogRecord exactly");

// The run description written as each file's second line: config file, policy, control rate,
// joint names (SDK order), mode and safety flag names (by value / bit), record size, field list.
std::string RunLogHeaderJson(const std::string& config_file, const std::string& policy_name,
                             double control_hz, const std::vector<std::string>& joints_sdk_order);

// A cycle plus its timing, as the loop hands it over.
struct TimedRecord {
  CycleRecord cycle;
  std::uint32_t index = 0;
  float compute_us = 0.0f;
  float period_us = 0.0f;
};

LogRecord ToLogRecord(const TimedRecord& record);

class RunLog {
 public:
  // Creates the directory if needed and opens the first file; throws std::runtime_error naming the
  // path. `header_json` is the run description (second line of each file). Not real-time.
  RunLog(const LoggingConfig& config, const std::string& header_json);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  // Queues one record; false (counted) if the ring is full. Real-time safe.
  bool Push(const TimedRecord& record) { return ring_->TryPush(record); }
  // Writes everything queued, closes the file and joins the logger thread. Idempotent.
  void Close();

  // Records refused by the full ring (the logger fell behind). Any thread.
  std::uint64_t dropped() const { return ring_->dropped(); }
  // Records that could not be written (file error). Any thread.
  std::uint64_t lost() const { return lost_.load(std::memory_order_relaxed); }
  std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }
  // Every file written, oldest first. Only after Close() (the logger thread adds to it).
  std::vector<std::string> files() const;

 private:
  static constexpr std::size_t kRingSize = 1024;  // 20 s at 50 Hz

  void LoggerMain();
  void OpenNextFile();

  LoggingConfig config_;
  std::string header_;
  std::unique_ptr<common::SpscRing<TimedRecord, kRingSize>> ring_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_bytes_ = 0;
  std::vector<std::string> files_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> lost_{0};
  std::thread logger_;
};

}  // namespace burrow::controller
