#include "drivers/dds/participant.h"

#include <chrono>
#include <fstream>
#include <map>
#include <string>
#include <thread>

#include <dirent.h>
#include <gtest/gtest.h>
#include <sched.h>

#include "common/domain_lease.h"
#include "common/thread_priority.h"
#include "tests/support/thrown_message.h"

namespace burrow::drivers::dds {
namespace {

using ::burrow::test_support::ThrownMessage;

TEST(ParticipantConfigTest, XmlNamesInterfaceLikeUnitreeSdk) {
  const std::string xml = CycloneConfigXml(ParticipantConfig{1, "lo"});
  EXPECT_NE(xml.find("<NetworkInterface name=\"lo\" priority=\"default\" multicast=\"default\"/>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<Domain Id=\"any\">"), std::string::npos) << xml;
}

TEST(ParticipantConfigTest, XmlUsesAddressAttributeForIpv4) {
  const std::string xml = CycloneConfigXml(ParticipantConfig{0, "192.168.123.99"});
  EXPECT_NE(xml.find("<NetworkInterface address=\"192.168.123.99\""), std::string::npos) << xml;
}

TEST(ParticipantConfigTest, XmlRaisesReceiveThreadsOnlyWhenAsked) {
  EXPECT_EQ(CycloneConfigXml(ParticipantConfig{1, "lo"}).find("<Threads>"), std::string::npos);
  const std::string xml = CycloneConfigXml(ParticipantConfig{1, "lo", 42});
  for (const char* name : kReceiveThreadNames) {
    EXPECT_NE(xml.find(std::string("<Thread name=\"") + name +
                       "\"><Scheduling><Class>realtime</Class><Priority>42</Priority></Scheduling></Thread>"),
              std::string::npos)
        << name << " in " << xml;
  }
  EXPECT_NE(xml.find("<MultipleReceiveThreads>false</MultipleReceiveThreads>"), std::string::npos) << xml;
}

// Name -> SCHED_FIFO priority (0 when not SCHED_FIFO) of every thread of this process.
std::map<std::string, int> ThreadFifoPriorities() {
  std::map<std::string, int> result;
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) return result;
  while (const dirent* entry = readdir(dir)) {
    if (entry->d_name[0] == '.') continue;
    std::string name;
    std::getline(std::ifstream(std::string("/proc/self/task/") + entry->d_name + "/comm"), name);
    const pid_t tid = std::stoi(entry->d_name);
    sched_param param{};
    const bool fifo = sched_getscheduler(tid) == SCHED_FIFO && sched_getparam(tid, &param) == 0;
    result[name] = fifo ? param.sched_priority : 0;
  }
  closedir(dir);
  return result;
}

// The same once Cyclone's receive thread has started (it may come up after the participant
// returns); without one in 5 s, what there is.
std::map<std::string, int> ThreadFifoPrioritiesOnceReceiving() {
  std::map<std::string, int> threads = ThreadFifoPriorities();
  for (int i = 0; i < 500 && !threads.count("recv"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    threads = ThreadFifoPriorities();
  }
  return threads;
}

// Cyclone's own threads, as it names them: the receive thread runs at the asked priority when the
// process may use it (root in CI); without the rights the participant still joins, and says why.
TEST(ParticipantConfigTest, ReceiveThreadsRunAtTheAskedPriorityOrExplain) {
  const common::DomainLease lease;
  const std::string allowed = common::CheckFifoPriorityAllowed(7);
  const Participant participant(ParticipantConfig{lease.id(), "lo", 7});
  const std::map<std::string, int> threads = ThreadFifoPrioritiesOnceReceiving();
  ASSERT_TRUE(threads.count("recv")) << "Cyclone's receive thread is not named recv";
  if (allowed.empty()) {
    EXPECT_EQ(participant.scheduling_warning(), "");
    EXPECT_EQ(participant.config().receive_fifo_priority, 7);
    EXPECT_EQ(threads.at("recv"), 7);
    EXPECT_FALSE(threads.count("recvUC")) << "one receive thread for all sockets";
    for (const auto& [name, priority] : threads) {
      if (name != "recv" && name != "dq.user") {
        EXPECT_EQ(priority, 0) << name << ": only the receive threads are raised";
      }
    }
  } else {
    EXPECT_NE(participant.scheduling_warning().find("DDS receive threads"), std::string::npos);
    EXPECT_EQ(participant.config().receive_fifo_priority, 0);
    EXPECT_EQ(threads.at("recv"), 0);
  }
}

// Cyclone would refuse to start a thread at a priority it cannot have, failing the whole domain:
// the participant joins with normal threads instead.
TEST(ParticipantConfigTest, ImpossibleReceivePriorityIsAWarningNotAFailure) {
  const common::DomainLease lease;
  const Participant participant(ParticipantConfig{lease.id(), "lo", 100});  // SCHED_FIFO is 1..99
  EXPECT_NE(participant.scheduling_warning().find("DDS receive threads: cannot set SCHED_FIFO priority 100"),
            std::string::npos)
      << participant.scheduling_warning();
  EXPECT_EQ(participant.config().receive_fifo_priority, 0);
  EXPECT_GT(participant.handle(), 0);
  const std::map<std::string, int> threads = ThreadFifoPrioritiesOnceReceiving();
  ASSERT_TRUE(threads.count("recv")) << "Cyclone's receive thread is not named recv";
  EXPECT_EQ(threads.at("recv"), 0);
}

// burrow's Cyclone log sink drops only the loopback multicast note; other messages still reach
// stderr as Cyclone writes them (here: a configuration error of a domain created directly).
TEST(ParticipantConfigTest, CycloneLogReachesStderrLessTheLoopbackNote) {
  const common::DomainLease lease;
  const common::DomainLease other;
  ::testing::internal::CaptureStderr();
  {
    const Participant participant(ParticipantConfig{lease.id(), "lo"});
    const std::string bad = "<CycloneDDS><Domain Id=\"any\"><Threads><Thread name=\"burrowNoSuchThread\"/>"
                            "</Threads></Domain></CycloneDDS>";
    EXPECT_LT(dds_create_domain(other.id(), bad.c_str()), 0);
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("is not multicast-capable"), std::string::npos) << err;
  EXPECT_NE(err.find("burrowNoSuchThread\"]: unknown thread"), std::string::npos) << err;
}

TEST(ParticipantConfigTest, MissingInterfaceIsAClearErrorListingAlternatives) {
  const std::string message = ThrownMessage<DdsError>([] { CheckNetworkInterface("burrow-no-such-if0"); });
  EXPECT_NE(message.find("'burrow-no-such-if0' does not exist"), std::string::npos) << message;
  EXPECT_NE(message.find(" lo"), std::string::npos) << "should list the loopback interface: " << message;
}

TEST(ParticipantConfigTest, UnknownAddressIsRejected) {
  EXPECT_THROW(CheckNetworkInterface("203.0.113.77"), DdsError);
}

TEST(ParticipantConfigTest, LoopbackExists) { EXPECT_NO_THROW(CheckNetworkInterface("lo")); }

// Fails before Cyclone starts, so no sockets are opened and nothing waits.
TEST(ParticipantConfigTest, ParticipantOnMissingInterfaceThrows) {
  EXPECT_THROW(Participant(ParticipantConfig{5, "burrow-no-such-if0"}), DdsError);
}

}  // namespace
}  // namespace burrow::drivers::dds
