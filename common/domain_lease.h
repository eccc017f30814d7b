#pragma once
// DomainLease: a DDS domain id that no other process on this machine holds at the same time.
//
// Sim-in-the-loop tests and burrow-eval's parallel trials each need a domain of their own, or one
// trial's controller would command another trial's robot. A lease is an exclusive flock on
// /tmp/burrow-domain-<id>.lock, held for the lease's lifetime and released by the kernel even if
// the process dies, so no stale lease survives a crash. Ids 0 (the Go2) and 1 (unitree_mujoco)
// are never handed out. Not for the real-time path.

#include <cstdint>

namespace burrow::common {

class DomainLease {
 public:
  // Takes the first free id in [first, last], starting at a point spread by the pid; throws
  // std::runtime_error when every id is held.
  explicit DomainLease(std::uint32_t first = 10, std::uint32_t last = 200);
  ~DomainLease();
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;

  std::uint32_t id() const { return id_; }

 private:
  std::uint32_t id_ = 0;
  int fd_ = -1;
};

}  // namespace burrow::common
