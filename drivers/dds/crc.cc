#include "drivers/dds/crc.h"

#include <array>
#include <cstring>

namespace burrow::drivers::dds {
namespace {

constexpr std::uint32_t kPolynomial = 0x04C11DB7u;

// Byte-at-a-time table for the MSB-first (non-reflected) CRC.
constexpr std::array<std::uint32_t, 256> MakeTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t byte = 0; byte < 256; ++byte) {
    std::uint32_t crc = byte << 24;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 0x80000000u) ? (crc << 1) ^ kPolynomial : crc << 1;
    table[byte] = crc;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kTable = MakeTable();

// Writes fields at their natural alignment into a zeroed buffer, as a C compiler lays them out.
class ImageWriter {
 public:
  ImageWriter(std::uint8_t* out, std::size_t size) : out_(out), size_(size) { std::memset(out, 0, size); }

  void U8(std::uint8_t v) { Put<std::uint8_t>(v); }
  void U16(std::uint16_t v) { Put<std::uint16_t>(v); }
  void I16(std::int16_t v) { Put<std::uint16_t>(v); }
  void U32(std::uint32_t v) { Put<std::uint32_t>(v); }
  void I32(std::int32_t v) { Put<std::uint32_t>(v); }
  void F32(float v) { Put<std::uint32_t>(v); }
  // Nested structs start at their alignment (4 for every Go2 struct).
  void BeginStruct() { offset_ = (offset_ + 3) / 4 * 4; }
  template <typename T, std::size_t N>
  void Array(const T (&values)[N], void (ImageWriter::*put)(T)) {
    for (const T& v : values) (this->*put)(v);
  }

 private:
  // Little-endian store of `value`'s bits at the next multiple of its size, like a C compiler.
  template <typename Bits, typename T>
  void Put(T value) {
    static_assert(sizeof(Bits) == sizeof(T), "bit pattern type must match the field");
    Bits bits;
    std::memcpy(&bits, &value, sizeof(bits));
    offset_ = (offset_ + sizeof(bits) - 1) / sizeof(bits) * sizeof(bits);
    for (std::size_t i = 0; i < sizeof(bits) && offset_ + i < size_; ++i) {
      out_[offset_ + i] = static_cast<std::uint8_t>(bits >> (8 * i));
    }
    offset_ += sizeof(bits);
  }

  std::uint8_t* out_;
  std::size_t size_;
  std::size_t offset_ = 0;
};

void PackImu(ImageWriter& w, const ImuState& imu) {
  w.BeginStruct();
  w.Array(imu.quaternion, &ImageWriter::F32);
  w.Array(imu.gyroscope, &ImageWriter::F32);
  w.Array(imu.accelerometer, &ImageWriter::F32);
  w.Array(imu.rpy, &ImageWriter::F32);
  w.U8(imu.temperature);
}

}  // namespace

std::uint32_t Crc32Words(const std::uint8_t* bytes, std::size_t word_count) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t w = 0; w < word_count; ++w) {
    const std::uint8_t* word = bytes + 4 * w;
    for (int b = 3; b >= 0; --b) crc = (crc << 8) ^ kTable[((crc >> 24) ^ word[b]) & 0xFFu];
  }
  return crc;
}

void PackLowCmdImage(const LowCmd& cmd, std::uint8_t (&image)[kLowCmdImageSize]) {
  ImageWriter w(image, kLowCmdImageSize);
  w.Array(cmd.head, &ImageWriter::U8);
  w.U8(cmd.level_flag);
  w.U8(cmd.frame_reserve);
  w.Array(cmd.sn, &ImageWriter::U32);
  w.Array(cmd.version, &ImageWriter::U32);
  w.U16(cmd.bandwidth);
  for (const MotorCmd& m : cmd.motor_cmd) {
    w.BeginStruct();
    w.U8(m.mode);
    w.F32(m.q);
    w.F32(m.dq);
    w.F32(m.tau);
    w.F32(m.kp);
    w.F32(m.kd);
    w.Array(m.reserve, &ImageWriter::U32);
  }
  w.BeginStruct();
  w.U8(cmd.bms_cmd.off);
  w.Array(cmd.bms_cmd.reserve, &ImageWriter::U8);
  w.Array(cmd.wireless_remote, &ImageWriter::U8);
  w.Array(cmd.led, &ImageWriter::U8);
  w.Array(cmd.fan, &ImageWriter::U8);
  w.U8(cmd.gpio);
  w.U32(cmd.reserve);
  w.U32(cmd.crc);
}

void PackLowStateImage(const LowState& state, std::uint8_t (&image)[kLowStateImageSize]) {
  ImageWriter w(image, kLowStateImageSize);
  w.Array(state.head, &ImageWriter::U8);
  w.U8(state.level_flag);
  w.U8(state.frame_reserve);
  w.Array(state.sn, &ImageWriter::U32);
  w.Array(state.version, &ImageWriter::U32);
  w.U16(state.bandwidth);
  PackImu(w, state.imu_state);
  for (const MotorState& m : state.motor_state) {
    w.BeginStruct();
    w.U8(m.mode);
    w.F32(m.q);
    w.F32(m.dq);
    w.F32(m.ddq);
    w.F32(m.tau_est);
    w.F32(m.q_raw);
    w.F32(m.dq_raw);
    w.F32(m.ddq_raw);
    w.U8(m.temperature);
    w.U32(m.lost);
    w.Array(m.reserve, &ImageWriter::U32);
  }
  const auto& bms = state.bms_state;
  w.BeginStruct();
  w.U8(bms.version_high);
  w.U8(bms.version_low);
  w.U8(bms.status);
  w.U8(bms.soc);
  w.I32(bms.current);
  w.U16(bms.cycle);
  w.Array(bms.bq_ntc, &ImageWriter::U8);
  w.Array(bms.mcu_ntc, &ImageWriter::U8);
  w.Array(bms.cell_vol, &ImageWriter::U16);
  w.Array(state.foot_force, &ImageWriter::I16);
  w.Array(state.foot_force_est, &ImageWriter::I16);
  w.U32(state.tick);
  w.Array(state.wireless_remote, &ImageWriter::U8);
  w.U8(state.bit_flag);
  w.F32(state.adc_reel);
  w.U8(state.temperature_ntc1);
  w.U8(state.temperature_ntc2);
  w.F32(state.power_v);
  w.F32(state.power_a);
  w.Array(state.fan_frequency, &ImageWriter::U16);
  w.U32(state.reserve);
  w.U32(state.crc);
}

std::uint32_t LowCmdCrc(const LowCmd& cmd) {
  std::uint8_t image[kLowCmdImageSize];
  PackLowCmdImage(cmd, image);
  return Crc32Words(image, kLowCmdImageSize / 4 - 1);
}

std::uint32_t LowStateCrc(const LowState& state) {
  std::uint8_t image[kLowStateImageSize];
  PackLowStateImage(state, image);
  return Crc32Words(image, kLowStateImageSize / 4 - 1);
}

}  // namespace burrow::drivers::dds
