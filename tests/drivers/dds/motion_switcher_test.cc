// MotionSwitcherClient against a small motion_switcher responder over real DDS (same process).

#include "drivers/dds/motion_switcher.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/drivers/dds/peer_process.h"
#include "tests/support/thrown_message.h"

namespace burrow::drivers::dds {
namespace {

using namespace std::chrono_literals;
using ::burrow::test_support::ThrownMessage;

// Answers CheckMode with the current mode name and clears it after `releases_needed` ReleaseMode
// calls (never if negative), the way the Go2's service behaves per notes §3.
class FakeMotionSwitcher {
 public:
  struct Behaviour {
    std::string mode_name;
    int releases_needed = 1;
    std::int32_t status_code = 0;
    bool silent = false;  // reads requests but never answers
  };

  FakeMotionSwitcher(const Participant& participant, Behaviour behaviour)
      : behaviour_(std::move(behaviour)),
        mode_name_(behaviour_.mode_name),
        request_topic_(
            participant.CreateTopic(kTopicMotionSwitcherRequest, MessageTraits<Request>::descriptor())),
        requests_(participant.CreateReader(request_topic_, kRpcReaderQos, nullptr)),
        responses_(participant, kTopicMotionSwitcherResponse, kRpcWriterQos),
        thread_([this] { Serve(); }) {}
  ~FakeMotionSwitcher() {
    stop_ = true;
    thread_.join();
  }

  std::vector<std::int64_t> api_ids() {
    std::lock_guard<std::mutex> lock(mutex_);
    return api_ids_;
  }

 private:
  void Serve() {
    while (!stop_) {
      void* samples[4] = {};
      dds_sample_info_t infos[4];
      const dds_return_t n = dds_take(requests_.get(), samples, infos, 4, 4);
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* request = static_cast<const Request*>(samples[i]);
        EXPECT_STREQ(request->parameter, "{}");
        const std::int64_t api = request->header.identity.api_id;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          api_ids_.push_back(api);
        }
        if (behaviour_.silent) continue;
        if (api == kApiReleaseMode && behaviour_.releases_needed >= 0 && --behaviour_.releases_needed <= 0) {
          mode_name_.clear();
        }
        std::string data = api == kApiCheckMode ? "{\"form\": \"0\", \"name\": \"" + mode_name_ + "\"}" : "";
        Response response{};
        response.header.identity = request->header.identity;
        response.header.status.code = behaviour_.status_code;
        response.data = &data[0];
        responses_.Write(response);
      }
      if (n > 0) dds_return_loan(requests_.get(), samples, n);
      std::this_thread::sleep_for(2ms);
    }
  }

  Behaviour behaviour_;
  std::string mode_name_;
  Entity request_topic_;
  Entity requests_;
  Writer<Response> responses_;
  std::mutex mutex_;
  std::vector<std::int64_t> api_ids_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class MotionSwitcherTest : public ::testing::Test {
 protected:
  MotionSwitcherTest() : participant_(ParticipantConfig{testing::UniqueDomain(21), "lo"}) {}

  ReleaseOptions FastOptions() const {
    ReleaseOptions options;
    options.call_timeout = 2000ms;
    options.total_timeout = 3000ms;
    options.recheck_interval = 100ms;
    return options;
  }

  Participant participant_;
};

TEST_F(MotionSwitcherTest, CheckModeReportsActiveModeName) {
  FakeMotionSwitcher responder(participant_, {"normal", 1, 0, false});
  MotionSwitcherClient client(participant_);
  const SportModeStatus status = client.CheckMode(2000ms);
  EXPECT_TRUE(status.active());
  EXPECT_EQ(status.name, "normal");
  EXPECT_EQ(status.form, "0");
  EXPECT_EQ(responder.api_ids(), std::vector<std::int64_t>{1001});
}

TEST_F(MotionSwitcherTest, AlreadyReleasedNeedsNoReleaseCall) {
  FakeMotionSwitcher responder(participant_, {"", 1, 0, false});
  MotionSwitcherClient client(participant_);
  client.ReleaseSportMode(FastOptions());
  EXPECT_EQ(responder.api_ids(), std::vector<std::int64_t>{1001});
}

TEST_F(MotionSwitcherTest, ReleaseSequenceIsQueryReleaseRequery) {
  FakeMotionSwitcher responder(participant_, {"ai", 2, 0, false});
  MotionSwitcherClient client(participant_);
  client.ReleaseSportMode(FastOptions());
  EXPECT_EQ(responder.api_ids(), (std::vector<std::int64_t>{1001, 1003, 1001, 1003, 1001}));
  EXPECT_FALSE(client.CheckMode(2000ms).active());
}

TEST_F(MotionSwitcherTest, ModeThatNeverReleasesIsAClearError) {
  FakeMotionSwitcher responder(participant_, {"advanced", -1, 0, false});
  MotionSwitcherClient client(participant_);
  EXPECT_EQ(ThrownMessage<DdsError>([&] { client.ReleaseSportMode(FastOptions()); }),
            "sport mode still active: advanced");
}

TEST_F(MotionSwitcherTest, SilentServiceTimesOut) {
  FakeMotionSwitcher responder(participant_, {"normal", 1, 0, true});
  MotionSwitcherClient client(participant_);
  const auto start = std::chrono::steady_clock::now();
  const std::string message = ThrownMessage<DdsError>([&] { client.CheckMode(300ms); });
  EXPECT_NE(message.find("CheckMode: no response within 300 ms"), std::string::npos) << message;
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s) << "must not hang";
}

TEST_F(MotionSwitcherTest, NoServiceAtAllIsReportedAsSuch) {
  MotionSwitcherClient client(participant_);
  const std::string message = ThrownMessage<DdsError>([&] { client.CheckMode(200ms); });
  EXPECT_NE(message.find("no motion_switcher service found"), std::string::npos) << message;
}

TEST_F(MotionSwitcherTest, ErrorStatusCodeIsReported) {
  FakeMotionSwitcher responder(participant_, {"normal", 1, 3203, false});
  MotionSwitcherClient client(participant_);
  const std::string message = ThrownMessage<DdsError>([&] { client.ReleaseMode(2000ms); });
  EXPECT_NE(message.find("ReleaseMode failed with status code 3203"), std::string::npos) << message;
}

}  // namespace
}  // namespace burrow::drivers::dds
