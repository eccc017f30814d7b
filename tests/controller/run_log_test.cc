#include "controller/run_log.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include "tests/support/thrown_message.h"

namespace burrow::controller {
namespace {

using ::burrow::test_support::ThrownMessage;

std::string FreshDirectory() {
  const std::string dir =
      ::testing::TempDir() + "/runlog_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::system(("rm -rf '" + dir + "'").c_str());
  return dir + "/nested";  // the log creates missing parents
}

TimedRecord MakeRecord(std::uint32_t index) {
  TimedRecord r;
  r.index = index;
  r.compute_us = 12.5f;
  r.cycle.time_s = index * 0.02;
  r.cycle.mode = Mode::kWalk;
  r.cycle.safety_flags = kJointClamped;
  for (int i = 0; i < common::kNumJoints; ++i) {
    r.cycle.state.q[i] = 0.01 * i + index;
    r.cycle.command.q[i] = -0.01 * i;
  }
  r.cycle.observation_size = 3;
  r.cycle.observation = {1.0f, 2.0f, 3.0f};
  return r;
}

// Pushes, letting the logger drain whenever the ring fills.
void PushAll(RunLog& log, std::uint32_t count) {
  for (std::uint32_t i = 0; i < count; ++i) {
    while (!log.Push(MakeRecord(i))) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

struct ReadBack {
  nlohmann::json header;
  std::vector<LogRecord> records;
};

ReadBack Read(const std::string& path) {
  ReadBack out;
  std::ifstream in(path, std::ios::binary);
  std::string magic, header;
  std::getline(in, magic);
  EXPECT_EQ(magic, "burrow-log 1");
  std::getline(in, header);
  out.header = nlohmann::json::parse(header);
  LogRecord record{};
  while (in.read(reinterpret_cast<char*>(&record), sizeof record)) out.records.push_back(record);
  return out;
}

TEST(RunLogTest, RecordsRoundTripThroughTheFile) {
  LoggingConfig config;
  config.directory = FreshDirectory();
  {
    RunLog log(config, RunLogHeaderJson("sim.yaml", "probe", 50.0, {"a", "b"}));
    PushAll(log, 300);
    log.Close();
    EXPECT_EQ(log.written(), 300u);
    EXPECT_EQ(log.dropped(), 0u);
    ASSERT_EQ(log.files().size(), 1u);
    const ReadBack back = Read(log.files()[0]);
    EXPECT_EQ(back.header["policy"], "probe");
    EXPECT_EQ(back.header["record_bytes"], sizeof(LogRecord));
    ASSERT_EQ(back.records.size(), 300u);
    const LogRecord& r = back.records[299];
    EXPECT_EQ(r.cycle, 299u);
    EXPECT_DOUBLE_EQ(r.time_s, 299 * 0.02);
    EXPECT_EQ(r.mode, static_cast<std::uint8_t>(Mode::kWalk));
    EXPECT_EQ(r.safety_flags, static_cast<std::uint32_t>(kJointClamped));
    EXPECT_FLOAT_EQ(r.q[5], static_cast<float>(0.05 + 299));
    EXPECT_FLOAT_EQ(r.q_target[5], -0.05f);
    EXPECT_EQ(r.observation_size, 3);
    EXPECT_FLOAT_EQ(r.observation[2], 3.0f);
    EXPECT_FLOAT_EQ(r.compute_us, 12.5f);
  }
}

TEST(RunLogTest, HeaderFieldsDescribeTheRecordExactly) {
  const nlohmann::json header = nlohmann::json::parse(RunLogHeaderJson("c.yaml", "p", 50.0, {"x"}));
  int bytes = 0;
  for (const auto& field : header["fields"]) {
    const std::string type = field["type"];
    const int size = type == "f8" ? 8 : type == "f4" || type == "u4" ? 4 : type == "u2" ? 2 : 1;
    bytes += size * field["count"].get<int>();
  }
  EXPECT_EQ(bytes, static_cast<int>(sizeof(LogRecord)));
  EXPECT_EQ(header["fields"][0]["name"], "time_s");
  EXPECT_EQ(header["modes"][static_cast<int>(Mode::kWalk)], "Walk");
  EXPECT_EQ(header["safety_flags"][6], SafetyFlagName(6));
}

TEST(RunLogTest, RotatesAtTheFileSizeAndCapsTheTotal) {
  LoggingConfig config;
  config.directory = FreshDirectory();
  config.max_file_mb = 1;
  config.max_total_mb = 2;
  const std::uint32_t per_file = (1024 * 1024) / sizeof(LogRecord);
  RunLog log(config, RunLogHeaderJson("sim.yaml", "probe", 50.0, {}));
  PushAll(log, per_file * 4);  // four files' worth
  log.Close();
  EXPECT_EQ(log.written(), per_file * 4);
  EXPECT_GE(log.files().size(), 4u);
  int existing = 0;
  off_t total = 0;
  for (const std::string& file : log.files()) {
    struct stat info {};
    if (stat(file.c_str(), &info) == 0) {
      ++existing;
      total += info.st_size;
      EXPECT_LE(info.st_size, 1024 * 1024) << file;
    }
  }
  EXPECT_LT(existing, static_cast<int>(log.files().size()));  // the oldest were deleted
  EXPECT_LE(total, 2 * 1024 * 1024 + 1024 * 1024);            // within the cap plus the open file
  struct stat newest {};
  EXPECT_EQ(stat(log.files().back().c_str(), &newest), 0) << "the newest file must survive";
}

TEST(RunLogTest, UnwritableDirectoryIsNamed) {
  LoggingConfig config;
  config.directory = "/proc/burrow-cannot-be-here";
  const std::string message = ThrownMessage<std::runtime_error>([&] { RunLog log(config, "{}"); });
  EXPECT_NE(message.find("/proc/burrow-cannot-be-here"), std::string::npos) << message;
}

}  // namespace
}  // namespace burrow::controller
