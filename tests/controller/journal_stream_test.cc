#include "controller/journal_stream.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "controller/preflight_check.h"

namespace burrow::controller {
namespace {

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "/journal_stream_" + name; }

// Sets JOURNAL_STREAM to the device and inode of `fd`, as systemd does for a service's stream.
void PointJournalStreamAt(int fd) {
  struct stat info {};
  ASSERT_EQ(fstat(fd, &info), 0);
  const std::string value = std::to_string(info.st_dev) + ":" + std::to_string(info.st_ino);
  setenv("JOURNAL_STREAM", value.c_str(), 1);
}

TEST(JournalStreamTest, NoJournalWithoutTheVariable) {
  unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(IsJournalStream(STDERR_FILENO));
}

TEST(JournalStreamTest, OnlyTheStreamTheVariableNamesIsTheJournal) {
  const int journal = open(TempPath("journal").c_str(), O_CREAT | O_WRONLY | O_TRUNC | O_CLOEXEC, 0600);
  const int other = open(TempPath("other").c_str(), O_CREAT | O_WRONLY | O_TRUNC | O_CLOEXEC, 0600);
  ASSERT_GE(journal, 0);
  ASSERT_GE(other, 0);
  PointJournalStreamAt(journal);
  EXPECT_TRUE(IsJournalStream(journal));
  EXPECT_FALSE(IsJournalStream(other));
  setenv("JOURNAL_STREAM", "garbage", 1);
  EXPECT_FALSE(IsJournalStream(journal));
  unsetenv("JOURNAL_STREAM");
  close(journal);
  close(other);
}

TEST(JournalStreamTest, PrefixesAreSdDaemonLevels) {
  EXPECT_STREQ(JournalPrefix(JournalLevel::kError, true), "<3>");
  EXPECT_STREQ(JournalPrefix(JournalLevel::kWarning, true), "<4>");
  EXPECT_STREQ(JournalPrefix(JournalLevel::kInfo, true), "<6>");
  EXPECT_STREQ(JournalPrefix(JournalLevel::kError, false), "");
}

// The checklist as the service's ExecStartPre writes it: stdout is the journal stream.
TEST(JournalStreamTest, ChecklistLinesCarryTheirLevelInTheJournal) {
  const std::string path = TempPath("checklist");
  const int file = open(path.c_str(), O_CREAT | O_WRONLY | O_TRUNC | O_CLOEXEC, 0600);
  ASSERT_GE(file, 0);
  std::fflush(stdout);
  const int saved_stdout = dup(STDOUT_FILENO);
  dup2(file, STDOUT_FILENO);
  PointJournalStreamAt(STDOUT_FILENO);
  const bool ok = PrintChecklist({{"deploy config", CheckStatus::kPass, "fine"},
                                  {"joystick", CheckStatus::kWarn, "absent"},
                                  {"robot state", CheckStatus::kFail, "no LowState"}});
  std::fflush(stdout);
  dup2(saved_stdout, STDOUT_FILENO);
  close(saved_stdout);
  close(file);
  unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(ok);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "<6>[ok  ] deploy config      fine\n"
            "<4>[warn] joystick           absent\n"
            "<3>[FAIL] robot state        no LowState\n"
            "<3>pre-flight checks FAILED\n");
}

}  // namespace
}  // namespace burrow::controller
