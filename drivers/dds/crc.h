#pragma once
// The CRC32 the Go2 firmware checks on LowCmd (and Unitree publishers put on LowState).
//
// Algorithm (unitree_sdk2 crc32_core; notes §2): poly 0x04C11DB7, init 0xFFFFFFFF, no reflection,
// no final XOR, fed 32-bit little-endian words MSB first — CRC-32/MPEG-2 over byte-swapped words.
// Coverage: the naturally aligned little-endian C image of the message with every padding byte
// zero (812 bytes for LowCmd, 1180 for LowState), all words but the last (the crc field itself).
// It is NOT computed over the CDR wire bytes. The image is packed field by field here, so garbage
// in a struct's padding (e.g. left by a deserializer) cannot change the result.
// All functions are real-time safe: no allocation, the image lives on the stack.

#include <cstddef>
#include <cstdint>

#include "drivers/dds/messages.h"

namespace burrow::drivers::dds {

inline constexpr std::size_t kLowCmdImageSize = 812;
inline constexpr std::size_t kLowStateImageSize = 1180;

// crc32_core over `word_count` 32-bit words taken little-endian from `bytes`.
std::uint32_t Crc32Words(const std::uint8_t* bytes, std::size_t word_count);

// Writes the zero-padded C image of `cmd` (crc field included as stored).
void PackLowCmdImage(const LowCmd& cmd, std::uint8_t (&image)[kLowCmdImageSize]);
void PackLowStateImage(const LowState& state, std::uint8_t (&image)[kLowStateImageSize]);

// The value the robot expects in `crc` (202 words of the LowCmd image).
std::uint32_t LowCmdCrc(const LowCmd& cmd);
// The value a Unitree publisher puts in LowState `crc` (294 words of the LowState image).
std::uint32_t LowStateCrc(const LowState& state);

}  // namespace burrow::drivers::dds
