#include "common/domain_lease.h"

#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace burrow::common {

DomainLease::DomainLease(std::uint32_t first, std::uint32_t last) {
  if (first < 2 || last < first) throw std::runtime_error("DomainLease: bad id range");
  const std::uint32_t span = last - first + 1;
  const std::uint32_t start = static_cast<std::uint32_t>(getpid()) % span;
  for (std::uint32_t k = 0; k < span; ++k) {
    const std::uint32_t id = first + (start + k) % span;
    const std::string path = "/tmp/burrow-domain-" + std::to_string(id) + ".lock";
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      id_ = id;
      fd_ = fd;
      return;
    }
    close(fd);
  }
  throw std::runtime_error("DomainLease: every DDS domain id in [" + std::to_string(first) + ", " +
                           std::to_string(last) + "] is held by another process");
}

DomainLease::~DomainLease() {
  if (fd_ >= 0) close(fd_);  // releases the flock
}

}  // namespace burrow::common
