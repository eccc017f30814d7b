#include "common/thread_priority.h"

#include <functional>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

namespace burrow::common {
namespace {

// Each case changes the scheduling of a thread of its own, never the test runner's.
void OnFreshThread(const std::function<void()>& body) { std::thread(body).join(); }

int CurrentPolicy(int* priority) {
  int policy = -1;
  sched_param param{};
  EXPECT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
  *priority = param.sched_priority;
  return policy;
}

TEST(ThreadPriorityTest, NoPriorityLeavesNormalScheduling) {
  OnFreshThread([] {
    EXPECT_EQ(SetThreadFifoPriority(0), "");
    EXPECT_EQ(SetThreadFifoPriority(-3), "");
    int priority = -1;
    EXPECT_EQ(CurrentPolicy(&priority), SCHED_OTHER);
  });
}

TEST(ThreadPriorityTest, AnImpossiblePriorityIsAWarningAndChangesNothing) {
  OnFreshThread([] {
    const std::string warning = SetThreadFifoPriority(100);  // SCHED_FIFO is 1..99
    EXPECT_NE(warning.find("SCHED_FIFO priority 100"), std::string::npos) << warning;
    EXPECT_NE(warning.find("normal scheduling"), std::string::npos) << warning;
    int priority = -1;
    EXPECT_EQ(CurrentPolicy(&priority), SCHED_OTHER);
  });
}

// With the rights (root, CAP_SYS_NICE, RLIMIT_RTPRIO) the thread runs SCHED_FIFO; without, it says
// why and stays as it was. Either way the result and the thread agree.
TEST(ThreadPriorityTest, FifoPriorityIsAppliedOrExplained) {
  OnFreshThread([] {
    const std::string warning = SetThreadFifoPriority(10);
    int priority = -1;
    const int policy = CurrentPolicy(&priority);
    if (warning.empty()) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(priority, 10);
    } else {
      EXPECT_NE(warning.find("LimitRTPRIO"), std::string::npos) << warning;
      EXPECT_EQ(policy, SCHED_OTHER);
    }
  });
}

// The check says what setting the priority would say, and leaves the calling thread as it was.
TEST(ThreadPriorityTest, CheckAgreesWithSettingAndLeavesTheCallerAlone) {
  OnFreshThread([] {
    EXPECT_EQ(CheckFifoPriorityAllowed(0), "");
    EXPECT_NE(CheckFifoPriorityAllowed(100).find("SCHED_FIFO priority 100"), std::string::npos);
    const std::string check = CheckFifoPriorityAllowed(10);
    int priority = -1;
    EXPECT_EQ(CurrentPolicy(&priority), SCHED_OTHER);
    EXPECT_EQ(check, SetThreadFifoPriority(10));
  });
}

TEST(ThreadPriorityTest, PinsToAnAllowedCpu) {
  OnFreshThread([] {
    cpu_set_t allowed;
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof allowed, &allowed), 0);
    int first = 0;
    while (!CPU_ISSET(first, &allowed)) ++first;
    EXPECT_EQ(PinThreadToCpu(-1, "the test thread"), "");
    cpu_set_t unchanged;
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof unchanged, &unchanged), 0);
    EXPECT_TRUE(CPU_EQUAL(&unchanged, &allowed));

    EXPECT_EQ(PinThreadToCpu(first, "the test thread"), "");
    cpu_set_t pinned;
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof pinned, &pinned), 0);
    EXPECT_EQ(CPU_COUNT(&pinned), 1);
    EXPECT_TRUE(CPU_ISSET(first, &pinned));
  });
}

TEST(ThreadPriorityTest, ACpuThatDoesNotExistIsAWarningNamingTheThread) {
  OnFreshThread([] {
    for (const int cpu : {CPU_SETSIZE - 1, CPU_SETSIZE + 5}) {
      const std::string warning = PinThreadToCpu(cpu, "the test thread");
      EXPECT_NE(warning.find("cannot pin the test thread to CPU " + std::to_string(cpu)), std::string::npos)
          << warning;
    }
  });
}

}  // namespace
}  // namespace burrow::common
