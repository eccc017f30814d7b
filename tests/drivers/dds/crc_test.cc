#include "drivers/dds/crc.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/dds/low_cmd.h"

namespace burrow::drivers::dds {
namespace {

constexpr const char* kVectorFile =
    BURROW_SOURCE_DIR "/../shared/reference/unitree_msgs/test_vectors/lowcmd_crc_vectors.txt";

struct ReferenceVectors {
  std::map<std::string, std::uint32_t> crc;  // "V1" -> crc
  std::vector<std::uint8_t> v3_image;        // 812 bytes, crc slot zero
};

// Reads the reference file; false if it is not there. Lines of interest: "V<n> ..." opens a
// vector, "crc = 0x<8 hex>" gives its CRC, "<4-digit offset>: <hex bytes>" is the V3 image.
bool LoadVectors(ReferenceVectors* out) {
  std::ifstream in(kVectorFile);
  if (!in) return false;
  std::string line;
  std::string current;
  while (std::getline(in, line)) {
    if (line.size() > 1 && line[0] == 'V' && std::isdigit(static_cast<unsigned char>(line[1]))) {
      current = line.substr(0, line.find_first_of(" \t"));
    }
    const std::size_t crc_at = line.find("crc = 0x");
    if (!current.empty() && crc_at != std::string::npos) {
      out->crc[current] = static_cast<std::uint32_t>(std::stoul(line.substr(crc_at + 8, 8), nullptr, 16));
    }
    if (line.size() > 5 && line[4] == ':' && std::all_of(line.begin(), line.begin() + 4, ::isdigit)) {
      EXPECT_EQ(std::stoul(line.substr(0, 4)), out->v3_image.size()) << "image offsets must be contiguous";
      std::istringstream bytes(line.substr(5));
      std::string hex;
      while (bytes >> hex) out->v3_image.push_back(static_cast<std::uint8_t>(std::stoul(hex, nullptr, 16)));
    }
  }
  return true;
}

#define LOAD_VECTORS_OR_SKIP(v)                                        \
  ReferenceVectors v;                                                  \
  if (!LoadVectors(&v))                                                \
  GTEST_SKIP() << "reference CRC vectors not found at " << kVectorFile \
               << " (they live in the shared reference folder next to the repository)"

// crc32_core as written in the notes (§2): bit by bit, word by word. An independent oracle for the
// table-driven implementation.
std::uint32_t BitwiseCrc32Core(const std::uint32_t* words, std::size_t count) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t w = 0; w < count; ++w) {
    const std::uint32_t data = words[w];
    for (int bit = 31; bit >= 0; --bit) {
      crc = (crc & 0x80000000u) ? (crc << 1) ^ 0x04C11DB7u : crc << 1;
      if (data & (1u << bit)) crc ^= 0x04C11DB7u;
    }
  }
  return crc;
}

LowCmd StandVectorCommand() {
  LowCmdBuilder builder;
  const float stand[3] = {0.0f, 0.67f, -1.3f};
  for (int i = 0; i < kUsedMotors; ++i) {
    MotorTarget t;
    t.q = stand[i % 3];
    t.kp = 60.0f;
    t.kd = 5.0f;
    EXPECT_EQ(builder.SetTarget(i, t), TargetStatus::kOk);
  }
  return builder.Build();
}

TEST(CrcTest, TableImplementationMatchesBitwiseCrc32Core) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint32_t> words(1 + rng() % 300);
    for (auto& w : words) w = rng();
    std::vector<std::uint8_t> bytes(words.size() * 4);
    for (std::size_t i = 0; i < words.size(); ++i) {
      for (int b = 0; b < 4; ++b) bytes[4 * i + b] = static_cast<std::uint8_t>(words[i] >> (8 * b));
    }
    ASSERT_EQ(Crc32Words(bytes.data(), words.size()), BitwiseCrc32Core(words.data(), words.size()));
  }
}

TEST(CrcTest, ZeroLowCmdMatchesVectorV1) {
  LOAD_VECTORS_OR_SKIP(v);
  ASSERT_TRUE(v.crc.count("V1"));
  LowCmd cmd;
  std::memset(&cmd, 0, sizeof(cmd));
  EXPECT_EQ(LowCmdCrc(cmd), v.crc["V1"]);
}

TEST(CrcTest, IdleLowCmdMatchesVectorV2) {
  LOAD_VECTORS_OR_SKIP(v);
  ASSERT_TRUE(v.crc.count("V2"));
  EXPECT_EQ(LowCmdCrc(IdleLowCmd()), v.crc["V2"]);
  LowCmdBuilder builder;
  EXPECT_EQ(builder.Build().crc, v.crc["V2"]);
}

TEST(CrcTest, StandCommandMatchesVectorV3CrcAndImage) {
  LOAD_VECTORS_OR_SKIP(v);
  ASSERT_TRUE(v.crc.count("V3"));
  ASSERT_EQ(v.v3_image.size(), kLowCmdImageSize);
  LowCmd cmd = StandVectorCommand();
  EXPECT_EQ(cmd.crc, v.crc["V3"]);
  cmd.crc = 0;  // the reference image leaves the crc slot zero
  std::uint8_t image[kLowCmdImageSize];
  PackLowCmdImage(cmd, image);
  for (std::size_t i = 0; i < kLowCmdImageSize; ++i) ASSERT_EQ(image[i], v.v3_image[i]) << "byte " << i;
  EXPECT_EQ(Crc32Words(v.v3_image.data(), kLowCmdImageSize / 4 - 1), v.crc["V3"]);
}

TEST(CrcTest, ZeroLowStateMatchesVectorV4) {
  LOAD_VECTORS_OR_SKIP(v);
  ASSERT_TRUE(v.crc.count("V4"));
  LowState state;
  std::memset(&state, 0, sizeof(state));
  EXPECT_EQ(LowStateCrc(state), v.crc["V4"]);
}

TEST(CrcTest, EveryReferenceVectorIsCovered) {
  LOAD_VECTORS_OR_SKIP(v);
  for (const auto& entry : v.crc) {
    EXPECT_TRUE(entry.first == "V1" || entry.first == "V2" || entry.first == "V3" || entry.first == "V4")
        << "new reference vector " << entry.first << " has no test";
  }
  EXPECT_EQ(v.crc.size(), 4u);
}

// Garbage in the struct's padding must not change the CRC (the robot zeroes padding).
TEST(CrcTest, PaddingContentsDoNotAffectCrc) {
  LowCmd clean = StandVectorCommand();
  LowCmd dirty;
  std::memset(&dirty, 0xA5, sizeof(dirty));
  dirty.head[0] = clean.head[0];
  dirty.head[1] = clean.head[1];
  dirty.level_flag = clean.level_flag;
  dirty.frame_reserve = clean.frame_reserve;
  std::memcpy(dirty.sn, clean.sn, sizeof(clean.sn));
  std::memcpy(dirty.version, clean.version, sizeof(clean.version));
  dirty.bandwidth = clean.bandwidth;
  for (int i = 0; i < kMotorSlots; ++i) {
    MotorCmd& d = dirty.motor_cmd[i];
    const MotorCmd& c = clean.motor_cmd[i];
    d.mode = c.mode;
    d.q = c.q;
    d.dq = c.dq;
    d.tau = c.tau;
    d.kp = c.kp;
    d.kd = c.kd;
    std::memcpy(d.reserve, c.reserve, sizeof(c.reserve));
  }
  dirty.bms_cmd = clean.bms_cmd;
  std::memcpy(dirty.wireless_remote, clean.wireless_remote, sizeof(clean.wireless_remote));
  std::memcpy(dirty.led, clean.led, sizeof(clean.led));
  std::memcpy(dirty.fan, clean.fan, sizeof(clean.fan));
  dirty.gpio = clean.gpio;
  dirty.reserve = clean.reserve;
  ASSERT_NE(std::memcmp(&dirty, &clean, sizeof(clean)), 0) << "padding should differ for this test";
  EXPECT_EQ(LowCmdCrc(dirty), LowCmdCrc(clean));
}

TEST(CrcTest, SingleBitFlipChangesLowStateCrc) {
  LowState state{};
  state.tick = 42;
  const std::uint32_t reference = LowStateCrc(state);
  state.motor_state[11].q = 1e-30f;
  EXPECT_NE(LowStateCrc(state), reference);
}

}  // namespace
}  // namespace burrow::drivers::dds
