#include "common/domain_lease.h"

#include <memory>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

namespace burrow::common {
namespace {

// These tests use ids above the default range (10..200), so they never compete with real leases.
TEST(DomainLeaseTest, ConcurrentLeasesAreDistinct) {
  std::vector<std::unique_ptr<DomainLease>> leases;
  std::set<std::uint32_t> ids;
  for (int i = 0; i < 5; ++i) {
    leases.push_back(std::make_unique<DomainLease>(201, 205));
    ids.insert(leases.back()->id());
  }
  EXPECT_EQ(ids.size(), 5u);
  for (std::uint32_t id : ids) {
    EXPECT_GE(id, 201u);
    EXPECT_LE(id, 205u);
  }
}

TEST(DomainLeaseTest, ExhaustedRangeIsAnError) {
  DomainLease a(210, 211), b(210, 211);
  EXPECT_THROW(DomainLease(210, 211), std::runtime_error);
}

TEST(DomainLeaseTest, ReleasedIdCanBeTakenAgain) {
  std::uint32_t first_id = 0;
  {
    DomainLease only(220, 220);
    first_id = only.id();
  }
  DomainLease again(220, 220);
  EXPECT_EQ(again.id(), first_id);
}

TEST(DomainLeaseTest, AnotherProcessCannotTakeAHeldId) {
  DomainLease held(225, 225);
  const pid_t child = fork();
  if (child == 0) {
    try {
      DomainLease taken(225, 225);
      _exit(1);  // must not succeed
    } catch (const std::runtime_error&) {
      _exit(0);
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

}  // namespace
}  // namespace burrow::common
