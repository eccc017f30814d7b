#pragma once
// The two helpers the V4L2 discovery and streaming code share.

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <string>

#include <sys/ioctl.h>

namespace burrow::drivers::camera::internal {

// ioctl, retried when a signal interrupts it; 0 or -1 with errno.
inline int Ioctl(int fd, unsigned long request, void* arg) {
  int rc;
  do {
    rc = ioctl(fd, request, arg);
  } while (rc == -1 && errno == EINTR);
  return rc;
}

// A fixed-size, NUL-padded (not always NUL-terminated) V4L2 text field.
inline std::string FieldText(const std::uint8_t* field, std::size_t size) {
  std::size_t length = 0;
  while (length < size && field[length] != 0) ++length;
  return std::string(reinterpret_cast<const char*>(field), length);
}

}  // namespace burrow::drivers::camera::internal
