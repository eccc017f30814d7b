#include "controller/run_log.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

namespace burrow::controller {
namespace {

template <std::size_t N, typename Source>
void CopyFloats(float (&to)[N], const Source& from) {
  for (std::size_t i = 0; i < N; ++i) to[i] = static_cast<float>(from[i]);
}

void MakeDirectories(const std::string& path) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
        throw std::runtime_error("cannot create log directory " + partial + ": " + std::strerror(errno));
      }
    }
    if (i < path.size()) partial += path[i];
  }
}

std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string RunLogHeaderJson(const std::string& config_file, const std::string& policy_name,
                             double control_hz, const std::vector<std::string>& joints_sdk_order) {
  std::string joints, fields, modes, flags;
  for (const std::string& name : joints_sdk_order) joints += (joints.empty() ? "" : ", ") + Quoted(name);
  for (int m = 0; m < static_cast<int>(Mode::kCount); ++m) {
    modes += (modes.empty() ? "" : ", ") + Quoted(ToString(static_cast<Mode>(m)));
  }
  for (int bit = 0; bit < kSafetyFlagCount; ++bit)
    flags += (flags.empty() ? "" : ", ") + Quoted(SafetyFlagName(bit));
  for (const LogField& f : kLogFields) {
    fields += std::string(fields.empty() ? "" : ", ") + "{\"name\": " + Quoted(f.name) +
              ", \"type\": " + Quoted(f.type) + ", \"count\": " + std::to_string(f.count) + "}";
  }
  return "{\"config\": " + Quoted(config_file) + ", \"policy\": " + Quoted(policy_name) +
         ", \"control_hz\": " + std::to_string(control_hz) +
         ", \"record_bytes\": " + std::to_string(sizeof(LogRecord)) + ", \"joints_sdk_order\": [" + joints +
         "], \"modes\": [" + modes + "], \"safety_flags\": [" + flags + "], \"fields\": [" + fields + "]}";
}

LogRecord ToLogRecord(const TimedRecord& r) {
  const CycleRecord& c = r.cycle;
  LogRecord out{};
  out.time_s = c.time_s;
  out.cycle = r.index;
  out.mode = static_cast<std::uint8_t>(c.mode);
  out.request = static_cast<std::uint8_t>(c.request);
  out.request_accepted = c.request_accepted ? 1 : 0;
  out.policy_status = static_cast<std::uint8_t>(c.policy_status);
  out.safety_flags = c.safety_flags;
  out.state_age_s = static_cast<float>(c.state_age_s);
  out.compute_us = r.compute_us;
  out.period_us = r.period_us;
  out.depth_age_s = static_cast<float>(c.depth_age_s);
  out.depth_valid_fraction = c.depth_valid_fraction;
  out.depth_compute_ms = c.depth_compute_ms;
  out.depth_sequence = static_cast<std::uint32_t>(c.depth_sequence);
  CopyFloats(out.q, c.state.q);
  CopyFloats(out.dq, c.state.dq);
  CopyFloats(out.tau_est, c.state.tau_est);
  CopyFloats(out.imu_quaternion, c.state.imu_quaternion);
  CopyFloats(out.imu_gyroscope, c.state.imu_gyroscope);
  CopyFloats(out.imu_rpy, c.state.imu_rpy);
  CopyFloats(out.foot_force, c.state.foot_force);
  const double velocity[3] = {c.velocity.vx, c.velocity.vy, c.velocity.wz};
  CopyFloats(out.velocity, velocity);
  CopyFloats(out.action, c.action);
  CopyFloats(out.q_target, c.command.q);
  CopyFloats(out.kp, c.command.kp);
  CopyFloats(out.kd, c.command.kd);
  out.observation_size = static_cast<std::uint32_t>(c.observation_size);
  CopyFloats(out.observation, c.observation);
  return out;
}

RunLog::RunLog(const LoggingConfig& config, const std::string& header_json)
    : config_(config),
      header_("burrow-log 1\n" + header_json + "\n"),
      ring_(std::make_unique<common::SpscRing<TimedRecord, kRingSize>>()) {
  MakeDirectories(config_.directory);
  OpenNextFile();
  logger_ = std::thread(&RunLog::LoggerMain, this);
}

RunLog::~RunLog() { Close(); }

void RunLog::OpenNextFile() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  const std::string path = config_.directory + "/burrow-" + stamp + "-" + std::to_string(getpid()) + "-" +
                           std::to_string(files_.size()) + ".log";
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot open log file " + path + ": " + std::strerror(errno));
  std::fwrite(header_.data(), 1, header_.size(), file_);
  file_bytes_ = header_.size();
  files_.push_back(path);

  // Size cap: delete the oldest burrow-*.log files of the directory beyond max_total_mb.
  std::vector<std::pair<std::string, off_t>> logs;
  if (DIR* dir = opendir(config_.directory.c_str())) {
    while (const dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      if (name.rfind("burrow-", 0) != 0 || name.size() < 4 || name.substr(name.size() - 4) != ".log")
        continue;
      struct stat info {};
      if (stat((config_.directory + "/" + name).c_str(), &info) == 0) logs.push_back({name, info.st_size});
    }
    closedir(dir);
  }
  std::sort(logs.begin(), logs.end());  // names start with a UTC time stamp: oldest first
  off_t total = 0;
  for (const auto& log : logs) total += log.second;
  const off_t cap = static_cast<off_t>(config_.max_total_mb) * 1024 * 1024;
  for (const auto& log : logs) {
    if (total <= cap || config_.directory + "/" + log.first == path) break;
    std::remove((config_.directory + "/" + log.first).c_str());
    total -= log.second;
  }
}

void RunLog::LoggerMain() {
  TimedRecord record;
  const std::uint64_t max_bytes = static_cast<std::uint64_t>(config_.max_file_mb) * 1024 * 1024;
  for (;;) {
    const bool stopping = stop_.load();
    bool any = false;
    while (ring_->TryPop(&record)) {
      const LogRecord out = ToLogRecord(record);
      if (file_ && file_bytes_ + sizeof out > max_bytes) {
        try {
          OpenNextFile();
        } catch (const std::exception& e) {
          // Rotation failed (disk full, directory gone): say so once, keep the loop running.
          std::fprintf(stderr, "burrow: logging stopped: %s\n", e.what());
          file_ = nullptr;
        }
      }
      if (!file_ || std::fwrite(&out, sizeof out, 1, file_) != 1) {
        lost_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      file_bytes_ += sizeof out;
      written_.fetch_add(1, std::memory_order_relaxed);
      any = true;
    }
    if (any) std::fflush(file_);
    if (stopping) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void RunLog::Close() {
  if (!logger_.joinable()) return;
  stop_.store(true);
  logger_.join();
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

std::vector<std::string> RunLog::files() const { return files_; }  // after Close(): see header

}  // namespace burrow::controller
