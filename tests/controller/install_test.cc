// `cmake --install` into a temporary prefix gives a working tree (docs/deploy-go2.md): the
// programs run, the installed deploy files find their robot description and policy inside the
// prefix, and the installed systemd unit points into the prefix and passes systemd-analyze verify.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include "common/domain_lease.h"
#include "tests/drivers/dds/peer_process.h"

namespace burrow::controller {
namespace {

namespace fs = std::filesystem;
using drivers::dds::testing::PeerProcess;

const std::string kBuild = BURROW_BINARY_DIR;
const std::string kPrefix = ::testing::TempDir() + "/burrow_install_" + std::to_string(getpid());
const std::string kConfig = kPrefix + "/share/burrow/config";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class InstallTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kPrefix);
    install_rc_ = PeerProcess(BURROW_CMAKE_COMMAND, {"--install", kBuild, "--prefix", kPrefix}, {}, true)
                      .Wait(&install_output_);
  }
  static void TearDownTestSuite() { fs::remove_all(kPrefix); }
  void SetUp() override { ASSERT_EQ(install_rc_, 0) << install_output_; }

  static int install_rc_;
  static std::string install_output_;
};
int InstallTest::install_rc_ = -1;
std::string InstallTest::install_output_;

std::vector<std::string> Programs() {
  std::vector<std::string> programs{"burrow-controller", "burrow-ctl", "burrow-dds", "burrow-infer", "burrow-camera"};
  if (BURROW_INSTALL_HAS_SIM) {
    programs.push_back("burrow-sim");
    programs.push_back("burrow-eval");
  }
  return programs;
}

TEST_F(InstallTest, EveryInstalledProgramRunsHelp) {
  for (const std::string& program : Programs()) {
    std::string output;
    EXPECT_EQ(PeerProcess(kPrefix + "/bin/" + program, {"--help"}, {}, true).Wait(&output), 0) << program << output;
    EXPECT_NE(output.find("Usage"), std::string::npos) << program << ": " << output;
  }
}

TEST_F(InstallTest, ConfigTreeAndDocsAreInstalled) {
  for (const char* file :
       {"/deploy/go2.yaml", "/deploy/sim.yaml", "/robots/go2/robot.yaml", "/robots/go2/go2.urdf",
        "/policies/go2_robot_lab/policy.yaml", "/policies/go2_robot_lab/policy.onnx", "/scenarios/pipe.yaml",
        "/eval/smoke.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(kConfig + file)) << kConfig + file;
  }
  EXPECT_FALSE(fs::exists(kConfig + "/systemd/burrow.service.in")) << "the template is not installed";
  for (const char* doc : {"README.md", "deploy-go2.md", "troubleshooting.md", "safety.md", "configuration.md"}) {
    EXPECT_TRUE(fs::is_regular_file(kPrefix + "/share/doc/burrow/" + doc)) << doc;
  }
}

TEST_F(InstallTest, InstalledUnitPointsIntoThePrefixAndVerifies) {
  const std::string unit = kPrefix + "/lib/systemd/system/burrow.service";
  const std::string text = ReadFile(unit);
  ASSERT_FALSE(text.empty()) << unit;
  EXPECT_EQ(text.find('@'), std::string::npos) << "every @VARIABLE@ is substituted:\n" << text;
  EXPECT_NE(text.find("ExecStartPre=" + kPrefix + "/bin/burrow-controller --check " + kConfig + "/deploy/go2.yaml\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("ExecStart=" + kPrefix + "/bin/burrow-controller " + kConfig + "/deploy/go2.yaml "),
            std::string::npos)
      << text;
  std::string output;
  EXPECT_EQ(PeerProcess(BURROW_SOURCE_DIR "/tests/controller/verify_systemd_unit.sh", {unit}, {}, true).Wait(&output), 0)
      << output;
}

// The robot's deploy file from the prefix, on loopback (a copy beside it with `interface: lo`, so
// the test never talks on the machine's real network): its robot description and policy load
// from inside the prefix; only the robot itself is missing.
TEST_F(InstallTest, InstalledRobotConfigFindsItsFilesInThePrefix) {
  std::string go2 = ReadFile(kConfig + "/deploy/go2.yaml");
  const std::string eth0 = "interface: eth0";
  ASSERT_NE(go2.find(eth0), std::string::npos);
  go2.replace(go2.find(eth0), eth0.size(), "interface: lo");
  const std::string copy = kConfig + "/deploy/go2_loopback.yaml";
  std::ofstream(copy) << go2;
  common::DomainLease lease;
  std::string output;
  const int rc = PeerProcess(kPrefix + "/bin/burrow-controller", {copy, "--check", "--domain", std::to_string(lease.id())})
                     .Wait(&output);
  EXPECT_EQ(rc, 1) << "no robot on the domain: " << output;
  EXPECT_NE(output.find("[ok  ] robot description  12 joints"), std::string::npos) << output;
  EXPECT_NE(output.find("(" + kConfig + "/deploy/../robots/go2/go2.urdf)"), std::string::npos) << output;
  EXPECT_NE(output.find("[ok  ] policy bundle      go2_robot_lab"), std::string::npos) << output;
  EXPECT_NE(output.find("[FAIL] robot state"), std::string::npos) << output;
}

// The installed simulator and controller together: `--check` of the installed sim.yaml passes.
TEST_F(InstallTest, InstalledSimConfigPassesTheCheckAgainstTheInstalledSimulator) {
  if (!BURROW_INSTALL_HAS_SIM) GTEST_SKIP() << "built without the simulator (BURROW_BUILD_SIM=OFF)";
  common::DomainLease lease;
  const std::string domain = std::to_string(lease.id());
  PeerProcess sim(kPrefix + "/bin/burrow-sim",
                  {"--scenario", kConfig + "/scenarios/flat.yaml", "--mode", "lockstep", "--domain", domain});
  std::string output;
  const int rc =
      PeerProcess(kPrefix + "/bin/burrow-controller", {kConfig + "/deploy/sim.yaml", "--check", "--domain", domain})
          .Wait(&output);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("(" + kConfig + "/deploy/../robots/go2/go2.urdf)"), std::string::npos) << output;
  EXPECT_NE(output.find("robot state        rt/lowstate from 1 writer"), std::string::npos) << output;
  sim.Signal(SIGTERM);
}

}  // namespace
}  // namespace burrow::controller
