// burrow-dds end to end: the real binary against the loopback peer.

#include <string>

#include <gtest/gtest.h>

#include "tests/drivers/dds/peer_process.h"

namespace burrow::drivers::dds {
namespace {

using testing::PeerPath;
using testing::PeerProcess;
using testing::UniqueDomain;

const std::string kTool = BURROW_BINARY_DIR "/bin/burrow-dds";

int RunTool(const std::vector<std::string>& args, std::string* output) {
  PeerProcess tool(kTool, args, {}, true);
  return tool.Wait(output);
}

TEST(BurrowDdsToolTest, HelpListsSubcommands) {
  std::string output;
  EXPECT_EQ(RunTool({"--help"}, &output), 0);
  for (const char* sub : {"echo", "hz", "list", "check"})
    EXPECT_NE(output.find(sub), std::string::npos) << sub;
}

TEST(BurrowDdsToolTest, MissingInterfaceIsAClearError) {
  std::string output;
  EXPECT_EQ(RunTool({"-n", "burrow-no-such-if0", "check"}, &output), 1);
  EXPECT_NE(output.find("network interface 'burrow-no-such-if0' does not exist"), std::string::npos)
      << output;
}

TEST(BurrowDdsToolTest, EchoShowsDecodedLowStateWithRate) {
  const std::uint32_t domain = UniqueDomain(31);
  PeerProcess peer(PeerPath(), {"publish-lowstate", std::to_string(domain), "1500", "500", "0"});
  std::string output;
  EXPECT_EQ(RunTool({"-d", std::to_string(domain), "echo", "lowstate", "-c", "3", "-p", "0.7"}, &output), 0);
  EXPECT_NE(output.find("--- rt/lowstate"), std::string::npos) << output;
  EXPECT_NE(output.find("Hz  age"), std::string::npos) << output;
  EXPECT_NE(output.find("FR q"), std::string::npos) << output;
  EXPECT_NE(output.find("crc_failures 0"), std::string::npos) << output;
}

TEST(BurrowDdsToolTest, CheckPassesAgainstAHealthySimulatedRobot) {
  const std::uint32_t domain = UniqueDomain(32);
  PeerProcess peer(PeerPath(), {"publish-lowstate", std::to_string(domain), "1500", "500", "0"});
  std::string output;
  EXPECT_EQ(RunTool({"-d", std::to_string(domain), "check", "-t", "1"}, &output), 0) << output;
  EXPECT_NE(output.find("rt/lowstate: 1 writer(s)"), std::string::npos) << output;
  EXPECT_NE(output.find("check: OK"), std::string::npos) << output;
}

TEST(BurrowDdsToolTest, CheckFlagsWrongCrc) {
  const std::uint32_t domain = UniqueDomain(33);
  PeerProcess peer(PeerPath(), {"publish-lowstate", std::to_string(domain), "1500", "500", "1"});
  std::string output;
  EXPECT_EQ(RunTool({"-d", std::to_string(domain), "check", "-t", "1"}, &output), 1) << output;
  EXPECT_NE(output.find("with wrong CRC"), std::string::npos) << output;
}

TEST(BurrowDdsToolTest, CheckFlagsASecondLowCmdWriter) {
  const std::uint32_t domain = UniqueDomain(34);
  PeerProcess state(PeerPath(), {"publish-lowstate", std::to_string(domain), "1500", "500", "0"});
  PeerProcess commands(PeerPath(), {"publish-lowcmd", std::to_string(domain), "3"});
  std::string output;
  EXPECT_EQ(RunTool({"-d", std::to_string(domain), "check", "-t", "1"}, &output), 1) << output;
  EXPECT_NE(output.find("someone already writes rt/lowcmd"), std::string::npos) << output;
}

TEST(BurrowDdsToolTest, ListShowsThePeersTopic) {
  const std::uint32_t domain = UniqueDomain(35);
  PeerProcess peer(PeerPath(), {"publish-lowstate", std::to_string(domain), "1500", "500", "0"});
  std::string output;
  EXPECT_EQ(RunTool({"-d", std::to_string(domain), "list", "-t", "1"}, &output), 0);
  EXPECT_NE(output.find("participants seen (other than this one): 1"), std::string::npos) << output;
  EXPECT_NE(output.find("rt/lowstate"), std::string::npos) << output;
  EXPECT_NE(output.find("unitree_go::msg::dds_::LowState_"), std::string::npos) << output;
}

}  // namespace
}  // namespace burrow::drivers::dds
