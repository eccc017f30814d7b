#include "drivers/dds/validation.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <dds/ddsi/ddsi_cdrstream.h>
#include <gtest/gtest.h>

#include "drivers/dds/crc.h"
#include "drivers/dds/low_cmd.h"

namespace burrow::drivers::dds {
namespace {

constexpr std::uint32_t kXcdr1 = 1;  // Cyclone 0.10 writes XCDR1 for these @final types (notes §6)

LowState PlausibleState() {
  LowState s{};
  s.imu_state.quaternion[0] = 1.0f;
  s.imu_state.accelerometer[2] = 9.81f;
  const float stand[3] = {0.0f, 0.67f, -1.3f};
  for (int i = 0; i < kUsedMotors; ++i) s.motor_state[i].q = stand[i % 3];
  s.tick = 1234;
  s.crc = LowStateCrc(s);
  return s;
}

TEST(ValidationTest, PlausibleLowStateIsValid) {
  EXPECT_EQ(CheckSample(PlausibleState(), CheckOptions{}), SampleCheck::kValid);
}

TEST(ValidationTest, WrongLowStateCrcIsRejectedUnlessDisabled) {
  LowState s = PlausibleState();
  s.crc ^= 0x80u;
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kBadCrc);
  EXPECT_EQ(CheckSample(s, CheckOptions{false}), SampleCheck::kValid);
}

TEST(ValidationTest, NanInJointOrImuIsNonFinite) {
  LowState s = PlausibleState();
  s.motor_state[5].dq = std::numeric_limits<float>::quiet_NaN();
  s.crc = LowStateCrc(s);
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kNonFinite);
  s = PlausibleState();
  s.imu_state.gyroscope[1] = std::numeric_limits<float>::infinity();
  s.crc = LowStateCrc(s);
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kNonFinite);
}

TEST(ValidationTest, ImpossibleJointAngleIsOutOfRange) {
  LowState s = PlausibleState();
  s.motor_state[11].q = -100.5f;
  s.crc = LowStateCrc(s);
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kOutOfRange);
  s.motor_state[11].q = 99.0f;  // implausible as a pose but not "impossible": the safety layer's job
  s.crc = LowStateCrc(s);
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kValid);
}

TEST(ValidationTest, UnusedMotorSlotsAreIgnored) {
  LowState s = PlausibleState();
  s.motor_state[15].q = std::numeric_limits<float>::quiet_NaN();
  s.crc = LowStateCrc(s);
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kValid);
}

TEST(ValidationTest, LowCmdHeaderAndCrcAreChecked) {
  LowCmdBuilder builder;
  LowCmd cmd = builder.Build();
  EXPECT_EQ(CheckSample(cmd, CheckOptions{}), SampleCheck::kValid);
  LowCmd bad_crc = cmd;
  bad_crc.crc += 1;
  EXPECT_EQ(CheckSample(bad_crc, CheckOptions{}), SampleCheck::kBadCrc);
  EXPECT_EQ(CheckSample(bad_crc, CheckOptions{false}), SampleCheck::kBadCrc)
      << "LowCmd CRC is always checked";
  LowCmd bad_head = cmd;
  bad_head.level_flag = 0xEE;
  bad_head.crc = LowCmdCrc(bad_head);
  EXPECT_EQ(CheckSample(bad_head, CheckOptions{}), SampleCheck::kBadHeader);
}

TEST(ValidationTest, WirelessControllerSticksBeyondUnitAreRejected) {
  WirelessController w{0.5f, -1.0f, 0.0f, 1.0f, 0};
  EXPECT_EQ(CheckSample(w, CheckOptions{}), SampleCheck::kValid);
  w.rx = 1.2f;
  EXPECT_EQ(CheckSample(w, CheckOptions{}), SampleCheck::kOutOfRange);
  w.rx = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(CheckSample(w, CheckOptions{}), SampleCheck::kNonFinite);
}

TEST(ValidationTest, SportModeStateNanIsRejected) {
  SportModeState s{};
  s.imu_state.quaternion[0] = 1.0f;
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kValid);
  s.velocity[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(CheckSample(s, CheckOptions{}), SampleCheck::kNonFinite);
}

// Cyclone's own receive-side decoding (normalize, then read into the C struct), as applied to
// every incoming sample. Returns false when Cyclone would drop the bytes.
template <typename Msg>
bool DecodeLikeCyclone(std::vector<unsigned char> bytes, Msg* out) {
  if (bytes.empty()) return false;  // Cyclone drops empty payloads before decoding (and data() may be null)
  const uint32_t* ops = MessageTraits<Msg>::descriptor()->m_ops;
  std::uint32_t offset = 0;
  if (dds_stream_normalize_data(reinterpret_cast<char*>(bytes.data()), &offset,
                                static_cast<std::uint32_t>(bytes.size()), false, kXcdr1, ops) == nullptr) {
    return false;
  }
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(bytes.size()), bytes.data(), kXcdr1);
  dds_stream_read(&is, reinterpret_cast<char*>(out), ops);
  dds_istream_fini(&is);
  return true;
}

template <typename Msg>
std::vector<unsigned char> SerializeLikeCyclone(const Msg& msg) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, kXcdr1);
  dds_stream_writeLE(&os, reinterpret_cast<const char*>(&msg), MessageTraits<Msg>::descriptor()->m_ops);
  std::vector<unsigned char> bytes(os.x.m_buffer, os.x.m_buffer + os.x.m_index);
  dds_ostreamLE_fini(&os);
  return bytes;
}

TEST(ValidationTest, RoundTripThroughCdrKeepsSampleValid) {
  const LowState sent = PlausibleState();
  const auto bytes = SerializeLikeCyclone(sent);
  EXPECT_EQ(bytes.size(), 1176u) << "XCDR1 payload of LowState_ without the 4-byte header";
  LowState got{};
  ASSERT_TRUE(DecodeLikeCyclone(bytes, &got));
  EXPECT_EQ(got.tick, sent.tick);
  EXPECT_EQ(CheckSample(got, CheckOptions{}), SampleCheck::kValid);
}

TEST(ValidationTest, TruncatedSamplesAreDroppedByDecoder) {
  const auto bytes = SerializeLikeCyclone(PlausibleState());
  for (std::size_t size = 0; size < bytes.size(); size += 7) {
    LowState got{};
    EXPECT_FALSE(DecodeLikeCyclone(std::vector<unsigned char>(bytes.begin(), bytes.begin() + size), &got))
        << size;
  }
  const auto cmd_bytes = SerializeLikeCyclone(LowCmdBuilder().Build());
  EXPECT_EQ(cmd_bytes.size(), 808u);
  LowCmd cmd{};
  EXPECT_FALSE(DecodeLikeCyclone(std::vector<unsigned char>(cmd_bytes.begin(), cmd_bytes.end() - 1), &cmd));
}

TEST(ValidationTest, OversizedSampleDecodesToTheSameMessage) {
  auto bytes = SerializeLikeCyclone(PlausibleState());
  bytes.resize(bytes.size() + 300, 0xCC);
  LowState got{};
  ASSERT_TRUE(DecodeLikeCyclone(bytes, &got));
  EXPECT_EQ(CheckSample(got, CheckOptions{}), SampleCheck::kValid);
}

// Random bytes through decode + validation: never a crash, never a valid sample (a random CRC
// matches with probability 2^-32; the seed is fixed).
TEST(ValidationFuzzTest, RandomBytesNeverYieldAValidLowStateOrLowCmd) {
  std::mt19937 rng(20261213);
  int decoded = 0;
  for (int iteration = 0; iteration < 3000; ++iteration) {
    std::vector<unsigned char> bytes(rng() % 1600);
    for (auto& b : bytes) b = static_cast<unsigned char>(rng());
    LowState state{};
    if (DecodeLikeCyclone(bytes, &state)) {
      ++decoded;
      EXPECT_NE(CheckSample(state, CheckOptions{}), SampleCheck::kValid) << "iteration " << iteration;
    }
    LowCmd cmd{};
    if (DecodeLikeCyclone(bytes, &cmd)) {
      EXPECT_NE(CheckSample(cmd, CheckOptions{}), SampleCheck::kValid);
    }
    WirelessController remote{};
    if (DecodeLikeCyclone(bytes, &remote)) CheckSample(remote, CheckOptions{});  // must not crash
  }
  EXPECT_GT(decoded, 0) << "the fuzz loop should reach validation, not only the decoder";
}

// Random bit flips of a valid sample: every flip is caught by CRC, or lies in bytes CDR ignores.
TEST(ValidationFuzzTest, BitFlipsInValidLowStateAreCaught) {
  std::mt19937 rng(99);
  const LowState original = PlausibleState();
  std::uint8_t original_image[kLowStateImageSize];
  PackLowStateImage(original, original_image);
  const auto clean = SerializeLikeCyclone(original);
  int caught = 0;
  for (int iteration = 0; iteration < 2000; ++iteration) {
    auto bytes = clean;
    const std::size_t bit = rng() % (bytes.size() * 8);
    bytes[bit / 8] ^= static_cast<unsigned char>(1u << (bit % 8));
    LowState got{};
    ASSERT_TRUE(DecodeLikeCyclone(bytes, &got));  // fixed-size type: any bytes of the right length decode
    std::uint8_t image[kLowStateImageSize];
    PackLowStateImage(got, image);
    if (std::memcmp(image, original_image, sizeof(image)) == 0) continue;  // flipped CDR padding
    EXPECT_NE(CheckSample(got, CheckOptions{}), SampleCheck::kValid) << "bit " << bit;
    ++caught;
  }
  EXPECT_GT(caught, 1500);  // about a tenth of LowState's CDR bytes are alignment padding
}

// The RPC envelope has strings and sequences: garbage lengths must not crash the decoder.
TEST(ValidationFuzzTest, RandomBytesThroughResponseDecoderDoNotCrash) {
  std::mt19937 rng(5);
  const uint32_t* ops = MessageTraits<Response>::descriptor()->m_ops;
  for (int iteration = 0; iteration < 3000; ++iteration) {
    std::vector<unsigned char> bytes(rng() % 200);
    for (auto& b : bytes) b = static_cast<unsigned char>(rng() % 4 == 0 ? rng() : rng() % 8);
    Response response;
    std::memset(&response, 0, sizeof(response));
    if (DecodeLikeCyclone(bytes, &response)) dds_stream_free_sample(&response, ops);
  }
}

TEST(ValidationTest, PrivilegedStateChecksOnlyTheUsedGrid) {
  PrivilegedState p{};
  p.scan_columns = 3;
  p.scan_rows = 2;
  p.scan_range = 1.0f;
  p.scan_down[6] = NAN;  // beyond the 3 x 2 points: unused
  EXPECT_EQ(CheckSample(p, CheckOptions{}), SampleCheck::kValid);
  p.scan_up[5] = INFINITY;
  EXPECT_EQ(CheckSample(p, CheckOptions{}), SampleCheck::kNonFinite);
  p.scan_up[5] = 0.0f;
  p.motor_strength[11] = NAN;
  EXPECT_EQ(CheckSample(p, CheckOptions{}), SampleCheck::kNonFinite);
  p.motor_strength[11] = 1.0f;
  for (const auto& [columns, rows] : {std::pair{0, 2}, std::pair{3, 0}, std::pair{17, 2}, std::pair{3, 17}}) {
    p.scan_columns = static_cast<std::uint16_t>(columns);
    p.scan_rows = static_cast<std::uint16_t>(rows);
    EXPECT_EQ(CheckSample(p, CheckOptions{}), SampleCheck::kOutOfRange) << columns << " x " << rows;
  }
}

}  // namespace
}  // namespace burrow::drivers::dds
