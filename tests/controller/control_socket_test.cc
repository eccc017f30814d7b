#include "controller/control_socket.h"

#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "controller/control_cycle.h"
#include "tests/support/thrown_message.h"

namespace burrow::controller {
namespace {

using ::burrow::test_support::ThrownMessage;

std::string SocketPath() {
  return ::testing::TempDir() + "/ctl_" + std::to_string(getpid()) + "_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".sock";
}

TEST(ControlSocketTest, RequestsReachTheLoopInOrder) {
  ControlSocket socket(SocketPath());
  EXPECT_EQ(SendControlCommand(socket.path(), "stand_up"), "ok");
  EXPECT_EQ(SendControlCommand(socket.path(), "walk\n"), "ok");
  EXPECT_EQ(socket.PopRequest(), Request::kStandUp);
  EXPECT_EQ(socket.PopRequest(), Request::kWalk);
  EXPECT_EQ(socket.PopRequest(), Request::kNone);
}

TEST(ControlSocketTest, VelocityIsStoredWithItsTime) {
  ControlSocket socket(SocketPath());
  TimedVelocity v;
  EXPECT_FALSE(socket.ReadVelocity(&v));
  EXPECT_EQ(SendControlCommand(socket.path(), "velocity 0.5 -0.1 0.2"), "ok");
  ASSERT_TRUE(socket.ReadVelocity(&v));
  EXPECT_DOUBLE_EQ(v.velocity.vx, 0.5);
  EXPECT_DOUBLE_EQ(v.velocity.vy, -0.1);
  EXPECT_DOUBLE_EQ(v.velocity.wz, 0.2);
  EXPECT_GT(v.receive_ns, 0);
}

TEST(ControlSocketTest, MalformedCommandsAreErrors) {
  ControlSocket socket(SocketPath());
  EXPECT_EQ(SendControlCommand(socket.path(), "velocity 1 nan 0").rfind("error", 0), 0u);
  EXPECT_EQ(SendControlCommand(socket.path(), "velocity 1").rfind("error", 0), 0u);
  const std::string reply = SendControlCommand(socket.path(), "jump");
  EXPECT_NE(reply.find("unknown command 'jump'"), std::string::npos) << reply;
  EXPECT_EQ(socket.PopRequest(), Request::kNone);
  TimedVelocity v;
  EXPECT_FALSE(socket.ReadVelocity(&v));
}

TEST(ControlSocketTest, StatusRepliesWithTheLatestSnapshot) {
  ControlSocket socket(SocketPath());
  EXPECT_EQ(SendControlCommand(socket.path(), "status"), "{\"running\": false}");
  StatusSnapshot s;
  s.mode = Mode::kStand;
  s.cycles = 42;
  socket.PublishStatus(s);
  const std::string reply = SendControlCommand(socket.path(), "status");
  EXPECT_NE(reply.find("\"mode\": \"Stand\""), std::string::npos) << reply;
  EXPECT_NE(reply.find("\"cycles\": 42"), std::string::npos) << reply;
}

// The bit number of a flag, for indexing StatusSnapshot::intervention_counts.
int Bit(SafetyFlag flag) { return __builtin_ctz(flag); }

TEST(ControlSocketTest, StatusCountsEachRaisedFlagByName) {
  ControlSocket socket(SocketPath());
  StatusSnapshot s;
  s.interventions = 722;
  s.intervention_counts[Bit(kJointClamped)] = 720;
  s.intervention_counts[Bit(kStateStale)] = 2;
  s.intervention_counts[Bit(kPrivilegedStale)] = 1;  // the last flag
  socket.PublishStatus(s);
  const std::string reply = SendControlCommand(socket.path(), "status");
  const nlohmann::json status = nlohmann::json::parse(reply, nullptr, false);
  ASSERT_TRUE(status.is_object()) << reply;
  EXPECT_EQ(status["interventions"], 722) << reply;
  const nlohmann::json expected = {{"joint_clamped", 720}, {"state_stale", 2}, {"privileged_stale", 1}};
  EXPECT_EQ(status["intervention_counts"], expected) << reply;  // flags never raised are left out

  socket.PublishStatus(StatusSnapshot{});
  const nlohmann::json none =
      nlohmann::json::parse(SendControlCommand(socket.path(), "status"), nullptr, false);
  ASSERT_TRUE(none.is_object());
  EXPECT_EQ(none["intervention_counts"], nlohmann::json::object());
}

TEST(ControlSocketTest, StatusWithEveryFlagCountedFitsTheReply) {
  ControlSocket socket(SocketPath());
  StatusSnapshot s;
  s.intervention_counts.fill(std::numeric_limits<std::uint64_t>::max());
  socket.PublishStatus(s);
  const std::string reply = SendControlCommand(socket.path(), "status");
  const nlohmann::json status = nlohmann::json::parse(reply, nullptr, false);
  ASSERT_TRUE(status.is_object()) << "truncated? " << reply;
  EXPECT_EQ(status["intervention_counts"].size(), static_cast<std::size_t>(kSafetyFlagCount));
  EXPECT_EQ(status["intervention_counts"]["estop"], std::numeric_limits<std::uint64_t>::max());
}

TEST(ControlSocketTest, NobodyListeningIsAClearError) {
  const std::string message =
      ThrownMessage<std::runtime_error>([] { SendControlCommand(SocketPath() + ".absent", "status", 200); });
  EXPECT_NE(message.find(".absent"), std::string::npos) << message;
}

TEST(ControlSocketTest, StatusLineShowsModeDepthAndInterventions) {
  StatusSnapshot s;
  s.time_s = 12.3;
  s.mode = Mode::kWalk;
  s.velocity = {0.5, 0.0, -0.1};
  s.state_age_s = 0.0001;
  s.interventions = 3;
  s.safety_flags = kJointClamped | kDepthStale;
  s.compute_us_max = 120;
  std::string line = FormatStatusLine(s);
  EXPECT_NE(line.find("Walk"), std::string::npos) << line;
  EXPECT_NE(line.find("0.50"), std::string::npos) << line;
  EXPECT_EQ(line.find("depth "), std::string::npos) << "no depth age without depth: " << line;
  EXPECT_NE(line.find("interventions 3 (joint_clamped,depth_stale)"), std::string::npos) << line;
  EXPECT_NE(line.find("cycle max 120 us"), std::string::npos) << line;
  s.depth_age_s = 0.045;
  line = FormatStatusLine(s);
  EXPECT_NE(line.find("depth   45 ms"), std::string::npos) << line;
  EXPECT_EQ(line.find('\n'), std::string::npos) << "one line";
}

}  // namespace
}  // namespace burrow::controller
